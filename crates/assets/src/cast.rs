//! The shipped cast: eight characters built from macro recipes (DATA.md, "Characters
//! measured with that recipe"; the paper's Table 1 and Fig. 12 cast). Unset macros stay at
//! 0.5 and the races at 1/3 each. `data_md` holds DATA.md's measured height, bust, waist and
//! hip (cm), used only to report how our measurements compare.
//!
//! [`held_out_cast`]: bodies Regrade does not ship, from the same recipe, for the tests only
//! (other ages, weights and heights than the shipped cast; built into a cache, never into
//! `public/`).

use crate::macro_weights::Macros;

pub struct CastMember {
    pub id: &'static str,
    pub name: &'static str,
    pub macros: Macros,
    /// Extra (non-macro) targets, relative to `targets/`, with their weights.
    pub extra_targets: &'static [(&'static str, f64)],
    /// DATA.md's height, bust, waist, hip, cm (none for the held-out bodies).
    pub data_md: Option<[f64; 4]>,
}

/// The id of the source character, whose helper garments are MakeHuman's own designs.
pub const SOURCE_ID: &str = "woman";

fn with(f: impl FnOnce(&mut Macros)) -> Macros {
    let mut m = Macros::default();
    f(&mut m);
    m
}

/// The eight characters, in DATA.md's order.
pub fn cast() -> Vec<CastMember> {
    vec![
        CastMember { id: "woman", name: "Woman (source)", macros: with(|m| m.gender = 0.0), extra_targets: &[], data_md: Some([159.0, 83.1, 71.2, 94.2]) },
        CastMember {
            id: "girl",
            name: "Girl, 10 years",
            macros: with(|m| {
                m.gender = 0.0;
                m.age = 0.1875;
            }),
            extra_targets: &[],
            data_md: Some([126.1, 59.3, 56.7, 72.5]),
        },
        CastMember { id: "man", name: "Man", macros: with(|m| m.gender = 1.0), extra_targets: &[], data_md: Some([173.0, 96.9, 76.8, 93.3]) },
        CastMember {
            id: "pregnant-woman",
            name: "Pregnant woman",
            macros: with(|m| m.gender = 0.0),
            extra_targets: &[("stomach/stomach-pregnant-incr", 1.0)],
            data_md: Some([159.0, 83.1, 86.0, 94.2]),
        },
        CastMember {
            id: "short-stocky-woman",
            name: "Short stocky woman",
            macros: with(|m| {
                m.gender = 0.0;
                m.height = 0.2;
                m.weight = 0.9;
                m.muscle = 0.7;
            }),
            extra_targets: &[],
            data_md: Some([137.0, 85.2, 67.1, 88.5]),
        },
        CastMember {
            id: "tall-thin-woman",
            name: "Tall thin woman",
            macros: with(|m| {
                m.gender = 0.0;
                m.height = 0.7;
                m.weight = 0.1;
            }),
            extra_targets: &[],
            data_md: Some([187.9, 91.1, 74.4, 99.3]),
        },
        CastMember {
            id: "heavy-man",
            name: "Heavy man",
            macros: with(|m| {
                m.gender = 1.0;
                m.weight = 1.0;
                m.muscle = 0.25;
            }),
            extra_targets: &[],
            data_md: Some([173.0, 112.8, 105.3, 111.5]),
        },
        CastMember {
            id: "fat-man",
            name: "Fat man",
            macros: with(|m| {
                m.gender = 1.0;
                m.weight = 1.0;
                m.muscle = 0.0;
            }),
            extra_targets: &[],
            data_md: Some([173.1, 126.7, 126.6, 125.4]),
        },
    ]
}

/// Bodies the tests transfer onto that Regrade does not ship: ages, weights and heights
/// between and beyond the shipped cast's (age 0.29 ≈ 15 years, 0.85 ≈ 70 years; DATA.md's
/// age scale; heights within 0.2–0.8).
pub fn held_out_cast() -> Vec<CastMember> {
    let member = |id, name, macros| CastMember { id, name, macros, extra_targets: &[], data_md: None };
    vec![
        member(
            "teen-girl",
            "Teen girl, 15 years",
            with(|m| {
                m.gender = 0.0;
                m.age = 0.29;
            }),
        ),
        member(
            "short-fat-woman",
            "Short fat woman",
            with(|m| {
                m.gender = 0.0;
                m.height = 0.25;
                m.weight = 1.0;
                m.muscle = 0.3;
            }),
        ),
        member(
            "tall-muscular-man",
            "Tall muscular man",
            with(|m| {
                m.gender = 1.0;
                m.height = 0.75;
                m.muscle = 1.0;
                m.weight = 0.6;
            }),
        ),
        member(
            "old-heavy-man",
            "Old heavy man, 70 years",
            with(|m| {
                m.gender = 1.0;
                m.age = 0.85;
                m.weight = 0.85;
                m.muscle = 0.3;
            }),
        ),
    ]
}
