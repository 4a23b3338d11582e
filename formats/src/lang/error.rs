//! Errors of the language-table parsers and validator.

use alloc::string::String;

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
        /// The rule broken, with the offending value.
        message: String,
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
