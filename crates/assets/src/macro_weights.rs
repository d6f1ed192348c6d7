//! The weight of each MakeHuman macro target for given macro values (DATA.md, "Macro
//! weighting", MakeHuman 1.x semantics).
//!
//! A macro target's file name lists the factors it stands for, e.g.
//! `universal-female-young-averagemuscle-maxweight` or `caucasian-male-old`; its weight is
//! the product of those factors. Notation: g = gender (0 female, 1 male), a = age (0.1875 ≈
//! 10 years, 0.5 = 25 years), m = muscle, w = weight, h = height, p = proportions, c = cup
//! size, f = breast firmness, and the race shares (normalised to sum 1).

use serde_json::{json, Value};

/// The macro values of one character.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Macros {
    pub gender: f64,
    pub age: f64,
    pub muscle: f64,
    pub weight: f64,
    pub height: f64,
    pub proportions: f64,
    pub cup_size: f64,
    pub firmness: f64,
    pub african: f64,
    pub asian: f64,
    pub caucasian: f64,
}

impl Default for Macros {
    /// Every macro at 0.5 and the three races at 1/3 each: the base mesh's defaults.
    fn default() -> Self {
        Macros {
            gender: 0.5,
            age: 0.5,
            muscle: 0.5,
            weight: 0.5,
            height: 0.5,
            proportions: 0.5,
            cup_size: 0.5,
            firmness: 0.5,
            african: 1.0 / 3.0,
            asian: 1.0 / 3.0,
            caucasian: 1.0 / 3.0,
        }
    }
}

/// The three weights of a min/average/max macro: max = max(0, 2v − 1), min = max(0, 1 − 2v),
/// average = the rest.
fn min_average_max(v: f64) -> [f64; 3] {
    let max = (2.0 * v - 1.0).max(0.0);
    let min = (1.0 - 2.0 * v).max(0.0);
    [min, 1.0 - min - max, max]
}

/// The weights of a macro with only min and max targets (height, proportions): 0.5 applies none.
fn min_max(v: f64) -> [f64; 2] {
    [(1.0 - 2.0 * v).max(0.0), (2.0 * v - 1.0).max(0.0)]
}

impl Macros {
    /// Baby, child, young and old weights for the age value.
    pub fn age_weights(&self) -> [f64; 4] {
        let a = self.age;
        if a < 0.5 {
            let baby = (1.0 - 5.333 * a).max(0.0);
            let young = (3.2 * (a - 0.1875)).max(0.0);
            let child = ((5.333 * a).min(1.0) - young).max(0.0);
            [baby, child, young, 0.0]
        } else {
            let old = 2.0 * a - 1.0;
            [0.0, 0.0, 1.0 - old, old]
        }
    }

    /// The factor a file-name word stands for, or `None` if the word names no macro factor.
    pub fn factor(&self, word: &str) -> Option<f64> {
        let race_sum = self.african + self.asian + self.caucasian;
        let race = |share: f64| if race_sum > 0.0 { share / race_sum } else { 1.0 / 3.0 };
        let [baby, child, young, old] = self.age_weights();
        let [min_muscle, average_muscle, max_muscle] = min_average_max(self.muscle);
        let [min_weight, average_weight, max_weight] = min_average_max(self.weight);
        let [min_cup, average_cup, max_cup] = min_average_max(self.cup_size);
        let [min_firmness, average_firmness, max_firmness] = min_average_max(self.firmness);
        let [min_height, max_height] = min_max(self.height);
        let [uncommon, ideal] = min_max(self.proportions);
        Some(match word {
            "universal" => 1.0,
            "female" => 1.0 - self.gender,
            "male" => self.gender,
            "baby" => baby,
            "child" => child,
            "young" => young,
            "old" => old,
            "minmuscle" => min_muscle,
            "averagemuscle" => average_muscle,
            "maxmuscle" => max_muscle,
            "minweight" => min_weight,
            "averageweight" => average_weight,
            "maxweight" => max_weight,
            "minheight" => min_height,
            "maxheight" => max_height,
            "uncommonproportions" => uncommon,
            "idealproportions" => ideal,
            "mincup" => min_cup,
            "averagecup" => average_cup,
            "maxcup" => max_cup,
            "minfirmness" => min_firmness,
            "averagefirmness" => average_firmness,
            "maxfirmness" => max_firmness,
            "african" => race(self.african),
            "asian" => race(self.asian),
            "caucasian" => race(self.caucasian),
            _ => return None,
        })
    }

    /// The weight of a macro target from its file stem (`…-averageweight`, no `.target.gz`),
    /// or `None` if some word of the stem is not a macro factor (so it is not a macro target).
    pub fn target_weight(&self, stem: &str) -> Option<f64> {
        stem.split('-').try_fold(1.0, |product, word| self.factor(word).map(|f| product * f))
    }

    /// The values as JSON, for a character's `recipe`.
    pub fn to_json(&self) -> Value {
        json!({
            "gender": self.gender, "age": self.age, "muscle": self.muscle, "weight": self.weight,
            "height": self.height, "proportions": self.proportions, "cupsize": self.cup_size,
            "firmness": self.firmness, "african": self.african, "asian": self.asian, "caucasian": self.caucasian,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn average_female_weights() {
        let m = Macros { gender: 0.0, ..Macros::default() };
        // Every macro at 0.5 for a female: young, average muscle and weight, no height or
        // proportions target, each race 1/3.
        assert_eq!(m.age_weights(), [0.0, 0.0, 1.0, 0.0]);
        assert!(close(m.target_weight("universal-female-young-averagemuscle-averageweight").unwrap(), 1.0));
        assert!(close(m.target_weight("caucasian-female-young").unwrap(), 1.0 / 3.0));
        assert!(close(m.target_weight("asian-female-young").unwrap(), 1.0 / 3.0));
        assert_eq!(m.target_weight("universal-male-young-averagemuscle-averageweight"), Some(0.0));
        assert_eq!(m.target_weight("female-young-averagemuscle-averageweight-maxheight"), Some(0.0));
        assert_eq!(m.target_weight("female-young-averagemuscle-averageweight-minheight"), Some(0.0));
        assert_eq!(m.target_weight("female-young-averagemuscle-averageweight-idealproportions"), Some(0.0));
        assert_eq!(m.target_weight("female-young-averagemuscle-averageweight-maxcup-averagefirmness"), Some(0.0));
        assert_eq!(m.target_weight("caucasian-female-old"), Some(0.0));
        assert_eq!(m.target_weight("breast-dist-decr"), None);
    }

    #[test]
    fn age_pieces_follow_data_md() {
        let at = |age: f64| Macros { age, ..Macros::default() }.age_weights();
        assert_eq!(at(0.0), [1.0, 0.0, 0.0, 0.0]);
        // 10 years: child almost 1 (5.333 × 0.1875 = 0.9999375), no young.
        let ten = at(0.1875);
        assert!(close(ten[0], 1.0 - 5.333 * 0.1875) && close(ten[1], 5.333 * 0.1875) && ten[2] == 0.0);
        let [baby, child, young, old] = at(0.4);
        assert!(baby == 0.0 && close(young, 3.2 * (0.4 - 0.1875)) && close(child, 1.0 - young) && old == 0.0);
        assert_eq!(at(0.75), [0.0, 0.0, 0.5, 0.5]);
        assert_eq!(at(1.0), [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn muscle_weight_height_pieces() {
        let m = Macros { gender: 1.0, weight: 0.9, muscle: 0.25, height: 0.2, proportions: 0.7, ..Macros::default() };
        assert!(close(m.factor("maxweight").unwrap(), 0.8));
        assert!(close(m.factor("averageweight").unwrap(), 0.2));
        assert_eq!(m.factor("minweight"), Some(0.0));
        assert!(close(m.factor("minmuscle").unwrap(), 0.5));
        assert!(close(m.factor("averagemuscle").unwrap(), 0.5));
        assert!(close(m.factor("minheight").unwrap(), 0.6));
        assert_eq!(m.factor("maxheight"), Some(0.0));
        assert!(close(m.factor("idealproportions").unwrap(), 0.4));
        assert!(close(m.target_weight("male-young-minmuscle-maxweight-minheight").unwrap(), 0.5 * 0.8 * 0.6));
    }

    #[test]
    fn races_are_normalised() {
        let m = Macros { african: 2.0, asian: 1.0, caucasian: 1.0, ..Macros::default() };
        assert!(close(m.factor("african").unwrap(), 0.5));
        assert!(close(m.factor("asian").unwrap(), 0.25));
    }
}
