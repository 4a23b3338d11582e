//! The rules every language table obeys (SPEC.md "Language table", validation), whatever its
//! source.

use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;

use super::error::{Arg, Message};
use super::{ClassKind, Item, LangError, LanguageTable, PAUSE, REST, Slot};

/// Largest target displacement accepted, mm: no fiducial of a speaking face moves further.
pub const MAX_TARGET_MM: f32 = 40.0;
/// Longest name (class, viseme, phone, language) in bytes.
pub const MAX_NAME_BYTES: usize = 32;
/// Longest description in bytes.
pub const MAX_DESCRIPTION_BYTES: usize = 512;
/// Most classes, visemes, or phones per class in a table.
pub const MAX_ITEMS: usize = 1024;

/// An error about the viseme or class `name`, named first in the message (`template`'s first
/// `{}`), the other arguments `more` after it.
fn named(item: Item, name: &str, template: &'static str, more: Vec<Arg>) -> LangError {
    let mut args = vec![Arg::quoted(name)];
    args.extend(more);
    invalid(item, Message::new(template, args))
}

/// `Ok` when a list of `len` items of the thing `name` is not empty and at most [`MAX_ITEMS`]
/// long; else the error `template`, which names the thing and then the limit.
fn count_within(
    item: Item,
    name: &str,
    len: usize,
    template: &'static str,
) -> Result<(), LangError> {
    if len == 0 || len > MAX_ITEMS {
        return Err(named(item, name, template, vec![Arg::from(MAX_ITEMS)]));
    }
    Ok(())
}

/// `Ok` when `index` is below `len` (the number of classes or visemes it points into); else the
/// error `template`, which names the thing `name` and then the index.
fn index_within(
    item: Item,
    name: &str,
    index: u16,
    len: usize,
    template: &'static str,
) -> Result<(), LangError> {
    if index as usize >= len {
        return Err(named(item, name, template, vec![Arg::from(index)]));
    }
    Ok(())
}

fn invalid(item: Item, message: Message) -> LangError {
    LangError::Invalid {
        item,
        line: 0,
        column: 0,
        message,
    }
}

fn check_range(item: Item, what: &str, v: f32, lo: f32, hi: f32) -> Result<(), LangError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(
            item,
            Message::new(
                "{} = {} is not in [{}, {}]",
                vec![Arg::from(what), Arg::from(v), Arg::from(lo), Arg::from(hi)],
            ),
        ))
    }
}

fn check_name(item: Item, what: &str, s: &str) -> Result<(), LangError> {
    if s.is_empty() || s.len() > MAX_NAME_BYTES {
        return Err(invalid(
            item,
            Message::new(
                "{} {} must have 1 to {} bytes",
                vec![Arg::from(what), Arg::quoted(&s), Arg::from(MAX_NAME_BYTES)],
            ),
        ));
    }
    if s.chars()
        .any(|c| c.is_whitespace() || c == '|' || c.is_control())
    {
        return Err(invalid(
            item,
            Message::new(
                "{} {} contains whitespace, '|' or a control character",
                vec![Arg::from(what), Arg::quoted(&s)],
            ),
        ));
    }
    Ok(())
}

impl LanguageTable {
    /// Checks every rule of SPEC.md: names unique and well-formed, every index in range, every
    /// number finite and plausible (targets within ±40 mm, instants in [0, 1) increasing, ...),
    /// every phone in one class only, every phone of `crate::phone::INVENTORY` in a class and
    /// both halves of every diphthong in vowel classes. Cost: O(phones² + rules); no panic on
    /// any value.
    pub fn validate(&self) -> Result<(), LangError> {
        check_name(Item::Header("name"), "language name", &self.name)?;
        if self.description.len() > MAX_DESCRIPTION_BYTES {
            return Err(invalid(
                Item::Header("description"),
                Message::new(
                    "longer than {} bytes",
                    vec![Arg::from(MAX_DESCRIPTION_BYTES)],
                ),
            ));
        }
        check_range(
            Item::Header("reference_mouth_width_mm"),
            "reference_mouth_width_mm",
            self.reference_mouth_width_mm,
            20.0,
            120.0,
        )?;
        check_range(
            Item::Header("diphthong_split"),
            "diphthong_split",
            self.diphthong_split,
            0.2,
            0.8,
        )?;
        check_range(
            Item::Header("min_pause_s"),
            "min_pause_s",
            self.min_pause_s,
            0.0,
            1.0,
        )?;
        check_range(
            Item::Header("rest_ease_s"),
            "rest_ease_s",
            self.rest_ease_s,
            0.01,
            1.0,
        )?;
        if !(1..=8).contains(&self.max_cluster) {
            return Err(invalid(
                Item::Header("max_cluster"),
                Message::new(
                    "max_cluster = {} is not in 1..=8",
                    vec![Arg::from(self.max_cluster)],
                ),
            ));
        }
        let nc = self.classes.len();
        let nv = self.visemes.len();
        for (header, n, template) in [
            ("class", nc, "{} classes (1..={} allowed)"),
            ("viseme", nv, "{} visemes (1..={} allowed)"),
        ] {
            if n == 0 || n > MAX_ITEMS {
                return Err(invalid(
                    Item::Header(header),
                    Message::new(template, vec![Arg::from(n), Arg::from(MAX_ITEMS)]),
                ));
            }
        }

        for (i, v) in self.visemes.iter().enumerate() {
            let item = Item::Viseme(i);
            check_name(item, "viseme name", &v.name)?;
            if v.name == REST {
                return Err(invalid(
                    item,
                    Message::new(
                        "the viseme name {} is reserved for silence",
                        vec![Arg::quoted(&REST)],
                    ),
                ));
            }
            if self.visemes[..i].iter().any(|w| w.name == v.name) {
                return Err(named(item, &v.name, "viseme {} is defined twice", vec![]));
            }
            if let Some(a) = v.aperture_mm {
                if !(a.is_finite() && (0.0..=30.0).contains(&a)) {
                    return Err(named(
                        item,
                        &v.name,
                        "viseme {}: aperture_mm = {} is not in [0, 30]",
                        vec![Arg::from(a)],
                    ));
                }
                if v.closure {
                    return Err(named(
                        item,
                        &v.name,
                        "viseme {}: closure already sets the aperture to 0",
                        vec![],
                    ));
                }
            }
            if v.at.is_empty() || v.at.len() > 2 {
                return Err(named(
                    item,
                    &v.name,
                    "viseme {}: `at` needs 1 or 2 instants",
                    vec![],
                ));
            }
            for &a in &v.at {
                if !(a.is_finite() && (0.0..1.0).contains(&a)) {
                    return Err(named(
                        item,
                        &v.name,
                        "viseme {}: instant {} is not in [0, 1)",
                        vec![Arg::from(a)],
                    ));
                }
            }
            if v.at.len() == 2 && v.at[0] >= v.at[1] {
                return Err(named(
                    item,
                    &v.name,
                    "viseme {}: instants must increase",
                    vec![],
                ));
            }
            for (k, t) in v.targets.iter().enumerate() {
                for &c in t {
                    if !(c.is_finite() && c.abs() <= MAX_TARGET_MM) {
                        return Err(named(
                            item,
                            &v.name,
                            "viseme {}: P{} component {} mm is not within ±{} mm",
                            vec![Arg::from(k + 1), Arg::from(c), Arg::from(MAX_TARGET_MM)],
                        ));
                    }
                }
            }
        }

        let mut phones: Vec<(&str, usize)> = Vec::new();
        for (i, c) in self.classes.iter().enumerate() {
            let item = Item::Class(i);
            check_name(item, "class name", &c.name)?;
            if c.name == "*" || c.name == PAUSE {
                return Err(named(
                    item,
                    &c.name,
                    "class name {} is reserved in patterns",
                    vec![],
                ));
            }
            if self.classes[..i].iter().any(|d| d.name == c.name) {
                return Err(named(item, &c.name, "class {} is defined twice", vec![]));
            }
            let acts = self.classes.get(c.acts_as as usize).ok_or_else(|| {
                named(
                    item,
                    &c.name,
                    "class {}: acts_as index {} out of range",
                    vec![Arg::from(c.acts_as)],
                )
            })?;
            if acts.acts_as != c.acts_as {
                return Err(named(
                    item,
                    &c.name,
                    "class {} acts as {}, which itself acts as another class",
                    vec![Arg::quoted(&acts.name)],
                ));
            }
            count_within(
                item,
                &c.name,
                c.phones.len(),
                "class {} needs 1..={} phones",
            )?;
            for p in &c.phones {
                check_name(item, "phone", p)?;
                if p == PAUSE {
                    return Err(named(
                        item,
                        &c.name,
                        "class {}: {} is the pause, not a phone",
                        vec![Arg::quoted(&PAUSE)],
                    ));
                }
                phones.push((p.as_str(), i));
            }
            index_within(
                item,
                &c.name,
                c.default,
                nv,
                "class {}: default viseme index {} out of range",
            )?;
            if c.rules.len() > MAX_ITEMS {
                return Err(named(item, &c.name, "class {}: too many rules", vec![]));
            }
            for r in &c.rules {
                index_within(
                    item,
                    &c.name,
                    r.viseme,
                    nv,
                    "class {}: rule viseme index {} out of range",
                )?;
                count_within(
                    item,
                    &c.name,
                    r.when.len(),
                    "class {}: a rule needs 1..={} contexts",
                )?;
                for ctx in &r.when {
                    for slot in [&ctx.prev, &ctx.next] {
                        if let Slot::Classes(set) = slot {
                            if set.is_empty() || set.len() > MAX_ITEMS {
                                return Err(named(
                                    item,
                                    &c.name,
                                    "class {}: empty or huge class set in a pattern",
                                    vec![],
                                ));
                            }
                            for &k in set {
                                index_within(
                                    item,
                                    &c.name,
                                    k,
                                    nc,
                                    "class {}: pattern class index {} out of range",
                                )?;
                            }
                        }
                    }
                }
            }
        }
        crate::sort::sort(&mut phones);
        if let Some(w) = phones.windows(2).find(|w| w[0].0 == w[1].0) {
            let (a, b) = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
            return Err(invalid(
                Item::Class(b),
                Message::new(
                    "phone {} is in class {} and in class {}",
                    vec![
                        Arg::quoted(&w[0].0),
                        Arg::quoted(&self.classes[a].name),
                        Arg::quoted(&self.classes[b].name),
                    ],
                ),
            ));
        }

        for &(s, r) in &self.pairs {
            for k in [s, r] {
                self.check_vowel_class(k, "pair class index {} is not a vowel class")?;
            }
            if s == r {
                return Err(invalid(
                    Item::Header("context"),
                    "a pair needs two different classes".into(),
                ));
            }
        }
        for (i, a) in self.pairs.iter().enumerate() {
            if self.pairs[..i]
                .iter()
                .any(|b| b.0 == a.0 || b.1 == a.1 || b.0 == a.1 || b.1 == a.0)
            {
                return Err(invalid(
                    Item::Header("context"),
                    "a class appears in two pairs".into(),
                ));
            }
        }
        if let Some(n) = self.neutral {
            self.check_vowel_class(n, "neutral class index {} is not a vowel class")?;
        }
        // Coverage: every phone of the canonical inventory is in a class, and both halves of
        // every diphthong are in vowel classes (the player splits diphthongs into two vowels).
        let missing = self.missing_phones(crate::phone::INVENTORY);
        if !missing.is_empty() {
            // By hand rather than `join`, which links a generic copy loop into the runtime.
            let mut list = String::new();
            for (k, p) in missing.iter().enumerate() {
                if k > 0 {
                    list.push(' ');
                }
                list.push_str(p);
            }
            return Err(invalid(
                Item::Header("class"),
                Message::new(
                    "phones of the inventory in no class: {}",
                    vec![Arg::from(list)],
                ),
            ));
        }
        for d in crate::phone::DIPHTHONGS {
            let Some((a, b)) = crate::phone::split_diphthong(d) else {
                continue;
            };
            for v in [a, b] {
                let vowel = self
                    .class_of(v)
                    .and_then(|c| self.class(c))
                    .is_some_and(|c| c.kind == ClassKind::Vowel);
                if !vowel {
                    return Err(invalid(
                        Item::Header("class"),
                        Message::new(
                            "diphthong {}: {} must be in a vowel class (diphthongs play as two vowels)",
                            vec![Arg::from(d), Arg::from(v)],
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `Ok` when `k` is the index of a vowel class; else the `context` error `template`, which
    /// names the index.
    fn check_vowel_class(&self, k: u16, template: &'static str) -> Result<(), LangError> {
        match self.classes.get(k as usize) {
            Some(c) if c.kind == ClassKind::Vowel => Ok(()),
            _ => Err(invalid(
                Item::Header("context"),
                Message::new(template, vec![Arg::from(k)]),
            )),
        }
    }
}
