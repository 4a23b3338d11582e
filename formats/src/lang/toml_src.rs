//! The TOML source form of a language table (`std` feature). Schema in SPEC.md ("Language
//! table"); the shipped tables are `assets/lang/*.toml`.

use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::{
    ClassKind, Context, Item, LangError, LanguageTable, PAUSE, PhoneClass, Rule, Slot, Viseme,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable {
    name: Spanned<String>,
    description: Option<Spanned<String>>,
    reference_mouth_width_mm: Spanned<f32>,
    diphthong_split: Spanned<f32>,
    min_pause_s: Spanned<f32>,
    rest_ease_s: Spanned<f32>,
    max_cluster: Spanned<u8>,
    context: Option<Spanned<RawContext>>,
    #[serde(rename = "class")]
    classes: Vec<Spanned<RawClass>>,
    #[serde(rename = "viseme")]
    visemes: Vec<Spanned<RawViseme>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContext {
    #[serde(default)]
    pairs: Vec<Spanned<[String; 2]>>,
    neutral: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawClass {
    name: Spanned<String>,
    kind: Spanned<String>,
    acts_as: Option<Spanned<String>>,
    phones: Vec<Spanned<String>>,
    #[serde(default)]
    rules: Vec<Spanned<RawRule>>,
    default: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRule {
    viseme: Spanned<String>,
    when: Vec<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawViseme {
    name: Spanned<String>,
    #[serde(default)]
    closure: bool,
    aperture_mm: Option<f32>,
    at: Vec<f32>,
    p1: [f32; 3],
    p2: [f32; 3],
    p3: [f32; 3],
    p4: [f32; 3],
}

/// 1-based line and column (in characters) of byte `offset` in `src`.
fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let mut off = offset.min(src.len());
    while !src.is_char_boundary(off) {
        off -= 1;
    }
    let before = &src[..off];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

struct Ctx<'a> {
    src: &'a str,
    name: &'a str,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, message: String) -> LangError {
        let (line, column) = line_col(self.src, span.start);
        LangError::Toml {
            name: self.name.to_string(),
            line,
            column,
            message,
        }
    }
}

impl LanguageTable {
    /// Parses and validates a table from TOML text. `name` (e.g. the file name) is put in
    /// errors. Errors carry the 1-based line and column: TOML syntax and shape errors as
    /// [`LangError::Toml`], broken table rules as [`LangError::Invalid`].
    pub fn from_toml_named(src: &str, name: &str) -> Result<LanguageTable, LangError> {
        let cx = Ctx { src, name };
        let raw: RawTable = toml::from_str(src).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            cx.err(span, e.message().to_string())
        })?;

        let class_names: Vec<&str> = raw
            .classes
            .iter()
            .map(|c| c.get_ref().name.get_ref().as_str())
            .collect();
        let viseme_names: Vec<&str> = raw
            .visemes
            .iter()
            .map(|v| v.get_ref().name.get_ref().as_str())
            .collect();
        let class_idx = |s: &Spanned<String>, what: &str| -> Result<u16, LangError> {
            class_names
                .iter()
                .position(|n| n == s.get_ref())
                .map(|i| i as u16)
                .ok_or_else(|| {
                    cx.err(
                        s.span(),
                        format!("{what}: no class is named {:?}", s.get_ref()),
                    )
                })
        };
        let viseme_idx = |s: &Spanned<String>| -> Result<u16, LangError> {
            viseme_names
                .iter()
                .position(|n| n == s.get_ref())
                .map(|i| i as u16)
                .ok_or_else(|| cx.err(s.span(), format!("no viseme is named {:?}", s.get_ref())))
        };

        let mut pairs = Vec::new();
        let mut neutral = None;
        if let Some(c) = &raw.context {
            for p in &c.get_ref().pairs {
                let [s, r] = p.get_ref();
                let find = |n: &str| {
                    class_names
                        .iter()
                        .position(|c| *c == n)
                        .map(|i| i as u16)
                        .ok_or_else(|| {
                            cx.err(p.span(), format!("context pair: no class is named {n:?}"))
                        })
                };
                pairs.push((find(s)?, find(r)?));
            }
            if let Some(n) = &c.get_ref().neutral {
                neutral = Some(class_idx(n, "context neutral")?);
            }
        }

        let mut visemes = Vec::with_capacity(raw.visemes.len());
        for v in &raw.visemes {
            let v = v.get_ref();
            visemes.push(Viseme {
                name: v.name.get_ref().clone(),
                closure: v.closure,
                aperture_mm: v.aperture_mm,
                at: v.at.clone(),
                targets: [v.p1, v.p2, v.p3, v.p4],
            });
        }

        let mut classes = Vec::with_capacity(raw.classes.len());
        for (i, c) in raw.classes.iter().enumerate() {
            let c = c.get_ref();
            let kind = match c.kind.get_ref().as_str() {
                "consonant" => ClassKind::Consonant,
                "vowel" => ClassKind::Vowel,
                other => {
                    return Err(cx.err(
                        c.kind.span(),
                        format!("kind must be \"consonant\" or \"vowel\", not {other:?}"),
                    ));
                }
            };
            let acts_as = match &c.acts_as {
                Some(a) => class_idx(a, "acts_as")?,
                None => i as u16,
            };
            let mut rules = Vec::with_capacity(c.rules.len());
            for r in &c.rules {
                let r = r.get_ref();
                let viseme = viseme_idx(&r.viseme)?;
                let mut when = Vec::with_capacity(r.when.len());
                for pat in &r.when {
                    when.push(parse_pattern(&cx, pat, c.name.get_ref(), &class_names)?);
                }
                rules.push(Rule { viseme, when });
            }
            classes.push(PhoneClass {
                name: c.name.get_ref().clone(),
                kind,
                acts_as,
                phones: c.phones.iter().map(|p| p.get_ref().clone()).collect(),
                rules,
                default: viseme_idx(&c.default)?,
            });
        }

        let table = LanguageTable {
            name: raw.name.get_ref().clone(),
            description: raw
                .description
                .as_ref()
                .map(|d| d.get_ref().clone())
                .unwrap_or_default(),
            reference_mouth_width_mm: *raw.reference_mouth_width_mm.get_ref(),
            diphthong_split: *raw.diphthong_split.get_ref(),
            min_pause_s: *raw.min_pause_s.get_ref(),
            rest_ease_s: *raw.rest_ease_s.get_ref(),
            max_cluster: *raw.max_cluster.get_ref(),
            pairs,
            neutral,
            classes,
            visemes,
        };
        table.validate().map_err(|e| match e {
            LangError::Invalid { item, message, .. } => {
                let span = match item {
                    Item::Header("name") => raw.name.span(),
                    Item::Header("description") => {
                        raw.description.as_ref().map(|d| d.span()).unwrap_or(0..0)
                    }
                    Item::Header("reference_mouth_width_mm") => raw.reference_mouth_width_mm.span(),
                    Item::Header("diphthong_split") => raw.diphthong_split.span(),
                    Item::Header("min_pause_s") => raw.min_pause_s.span(),
                    Item::Header("rest_ease_s") => raw.rest_ease_s.span(),
                    Item::Header("max_cluster") => raw.max_cluster.span(),
                    Item::Header("context") => {
                        raw.context.as_ref().map(|c| c.span()).unwrap_or(0..0)
                    }
                    Item::Header("class") => raw
                        .classes
                        .first()
                        .map(|c| c.get_ref().name.span())
                        .unwrap_or(0..0),
                    Item::Header(_) => 0..0,
                    Item::Class(i) => raw
                        .classes
                        .get(i)
                        .map(|c| c.get_ref().name.span())
                        .unwrap_or(0..0),
                    Item::Viseme(i) => raw
                        .visemes
                        .get(i)
                        .map(|v| v.get_ref().name.span())
                        .unwrap_or(0..0),
                };
                let (line, column) = line_col(src, span.start);
                LangError::Invalid {
                    item,
                    line,
                    column,
                    message,
                }
            }
            other => other,
        })?;
        Ok(table)
    }

    /// [`from_toml_named`](Self::from_toml_named) with the name `<toml>`.
    pub fn from_toml(src: &str) -> Result<LanguageTable, LangError> {
        Self::from_toml_named(src, "<toml>")
    }
}

/// `prev SELF next`, each side `*`, `_` or `a|b|c` (class names).
fn parse_pattern(
    cx: &Ctx<'_>,
    pat: &Spanned<String>,
    class: &str,
    names: &[&str],
) -> Result<Context, LangError> {
    let fields: Vec<&str> = pat.get_ref().split_whitespace().collect();
    let [prev, me, next] = fields.as_slice() else {
        return Err(cx.err(
            pat.span(),
            format!(
                "pattern {:?} must be three fields `prev {class} next`",
                pat.get_ref()
            ),
        ));
    };
    if *me != class {
        return Err(cx.err(
            pat.span(),
            format!(
                "pattern {:?}: the middle field must be the class name {class:?}",
                pat.get_ref()
            ),
        ));
    }
    let slot = |s: &str| -> Result<Slot, LangError> {
        match s {
            "*" => Ok(Slot::Any),
            PAUSE => Ok(Slot::Boundary),
            _ => {
                let mut set = Vec::new();
                for n in s.split('|') {
                    let i = names.iter().position(|c| *c == n).ok_or_else(|| {
                        cx.err(
                            pat.span(),
                            format!("pattern {:?}: no class is named {n:?}", pat.get_ref()),
                        )
                    })?;
                    if !set.contains(&(i as u16)) {
                        set.push(i as u16);
                    }
                }
                Ok(Slot::Classes(set))
            }
        }
    };
    Ok(Context {
        prev: slot(prev)?,
        next: slot(next)?,
    })
}
