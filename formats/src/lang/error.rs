//! Errors of the language-table parsers and validator.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// The part of a table an [`LangError::Invalid`] is about (the TOML parser turns it into a line
/// and column).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    /// A top-level field (`name`, `reference_mouth_width_mm`, `[context]`, ...).
    Header(&'static str),
    /// The class at this index in [`super::LanguageTable::classes`].
    Class(usize),
    /// The viseme at this index in [`super::LanguageTable::visemes`].
    Viseme(usize),
}

/// Why a language table was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LangError {
    /// The TOML text is malformed or has the wrong shape (unknown key, wrong type, bad
    /// pattern). Line and column are 1-based, columns counted in characters.
    #[error("{name}:{line}:{column}: {message}")]
    Toml {
        /// The name given to the parser (file name) for messages.
        name: String,
        /// 1-based line.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// What is wrong (from the TOML parser or the schema check).
        message: String,
    },
    /// The table is well-formed but breaks a rule of SPEC.md (unknown viseme, duplicate phone,
    /// number out of range, ...). From TOML the error carries the line and column of the item.
    #[error(
        "{}invalid language table ({item:?}): {message}",
        location(line, column)
    )]
    Invalid {
        /// The part of the table at fault.
        item: Item,
        /// 1-based line of the item in the TOML source, 0 when the table did not come from TOML.
        line: usize,
        /// 1-based column, 0 when unknown.
        column: usize,
        /// The rule broken, with the offending value (formatted only when displayed).
        message: Message,
    },
    /// The binary form is truncated, corrupt or hostile.
    #[error("language table binary: {what} at byte {offset}")]
    Binary {
        /// Byte offset in the binary where the problem was found.
        offset: usize,
        /// What is wrong there.
        what: &'static str,
    },
}

fn location(line: &usize, column: &usize) -> String {
    if *line == 0 {
        String::new()
    } else {
        alloc::format!("line {line}, column {column}: ")
    }
}

/// One value of a [`Message`], kept as data until the message is displayed.
#[derive(Clone, Debug, PartialEq)]
pub enum Arg {
    /// Text shown as is.
    Text(String),
    /// A name shown quoted and escaped, as `{:?}` does.
    Quoted(String),
    /// A number (mm, s or a plain value), shown as `{}` shows an `f32`.
    Number(f32),
    /// An integer (index, count).
    Int(u64),
}

impl Arg {
    /// A name, shown quoted.
    pub fn quoted<S: AsRef<str> + ?Sized>(s: &S) -> Arg {
        Arg::Quoted(String::from(s.as_ref()))
    }
}

impl From<&str> for Arg {
    fn from(s: &str) -> Arg {
        Arg::Text(String::from(s))
    }
}
impl From<&&str> for Arg {
    fn from(s: &&str) -> Arg {
        Arg::Text(String::from(*s))
    }
}
impl From<String> for Arg {
    fn from(s: String) -> Arg {
        Arg::Text(s)
    }
}
impl From<&String> for Arg {
    fn from(s: &String) -> Arg {
        Arg::Text(s.clone())
    }
}
impl From<f32> for Arg {
    fn from(v: f32) -> Arg {
        Arg::Number(v)
    }
}
macro_rules! int_arg {
    ($($t:ty),*) => {$(
        impl From<$t> for Arg {
            fn from(v: $t) -> Arg {
                Arg::Int(v as u64)
            }
        }
    )*};
}
int_arg!(u8, u16, u32, usize);
impl From<&u16> for Arg {
    fn from(v: &u16) -> Arg {
        Arg::Int(u64::from(*v))
    }
}

impl From<&'static str> for Message {
    /// A message without values.
    fn from(s: &'static str) -> Message {
        Message::new(s, Vec::new())
    }
}

/// The text of an [`LangError::Invalid`]: a fixed template whose `{}` are filled with the
/// values, in order, when displayed. Building one formats nothing, so validation links no
/// number or escape formatting code unless the error is shown (this keeps the `no_std`
/// runtime small). Compare through `to_string()`.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    template: &'static str,
    args: Vec<Arg>,
}

impl Message {
    /// A message from a template with one `{}` per value.
    pub fn new(template: &'static str, args: Vec<Arg>) -> Message {
        Message { template, args }
    }
}

impl fmt::Display for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut args = self.args.iter();
        let mut rest = self.template;
        while let Some(at) = rest.find("{}") {
            f.write_str(&rest[..at])?;
            match args.next() {
                Some(Arg::Text(s)) => f.write_str(s)?,
                Some(Arg::Quoted(s)) => write!(f, "{s:?}")?,
                Some(Arg::Number(v)) => write!(f, "{v}")?,
                Some(Arg::Int(v)) => write!(f, "{v}")?,
                None => f.write_str("{}")?,
            }
            rest = &rest[at + 2..];
        }
        f.write_str(rest)
    }
}
