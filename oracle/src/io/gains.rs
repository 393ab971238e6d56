//! `--gains k1=0.6,k2=0.6,...`: named gain overrides, kept as text so that each
//! implementation reads them as its original would (a LISP single-float literal, a C++
//! `#define` double converted to a `float` member).

use anyhow::bail;

/// Every gain name any implementation knows, with what it means.
pub const GAIN_NAMES: [(&str, &str); 7] = [
    ("k1", "roll and pitch error gain (K1)"),
    ("k2", "heading error gain (K2)"),
    ("k3", "velocity (water-speed) error gain (K3)"),
    ("k4", "current error gain (K4)"),
    ("kb", "rate-bias gain"),
    ("current_north", "initial north current estimate, ft/s"),
    ("current_east", "initial east current estimate, ft/s"),
];

/// The gains the LISP port and the reference take (every name).
pub const LISP_GAINS: &[&str] = &["k1", "k2", "k3", "k4", "kb", "current_north", "current_east"];
/// The gains the C++ port takes: the four `#define`s of toetypes.h.
pub const CPP_GAINS: &[&str] = &["k1", "k2", "k3", "k4"];

/// Explicit Euler at Δt = 0.1 s is stable for k·Δt < 2: a gain above 20 cannot be meant.
pub const MAX_GAIN: f64 = 20.0;
/// A current estimate beyond 100 ft/s (60 knots) cannot be meant.
pub const MAX_CURRENT: f64 = 100.0;

/// Parsed `--gains`: names and their decimal text, in the order given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GainOverrides {
    entries: Vec<(String, String)>,
}

impl GainOverrides {
    /// Parses `name=value,name=value`; checks names and ranges (not which implementation
    /// accepts which name: see [`GainOverrides::check_known`]).
    pub fn parse(text: &str) -> anyhow::Result<GainOverrides> {
        let mut entries: Vec<(String, String)> = vec![];
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((name, value)) = item.split_once('=') else {
                bail!("--gains: expected name=value, found `{item}`");
            };
            let (name, value) = (name.trim(), value.trim());
            if !GAIN_NAMES.iter().any(|(n, _)| *n == name) {
                bail!(
                    "--gains: unknown gain `{name}`; known: {}",
                    GAIN_NAMES.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
                );
            }
            let v: f64 = match value.parse() {
                Ok(v) if f64::is_finite(v) => v,
                _ => bail!("--gains: `{name}`: expected a finite number, found `{value}`"),
            };
            if name.starts_with("current") {
                if v.abs() > MAX_CURRENT {
                    bail!("--gains: `{name}` = {v} is out of range: expected |value| ≤ {MAX_CURRENT} ft/s");
                }
            } else if !(0.0..=MAX_GAIN).contains(&v) {
                bail!("--gains: `{name}` = {v} is out of range: expected 0 ≤ gain ≤ {MAX_GAIN} (explicit Euler at Δt = 0.1 s is unstable beyond)");
            }
            if entries.iter().any(|(n, _)| n == name) {
                bail!("--gains: `{name}` given twice");
            }
            entries.push((name.to_string(), value.to_string()));
        }
        Ok(GainOverrides { entries })
    }

    /// Fails if a gain is not one `implementation` has.
    pub fn check_known(&self, implementation: &str, known: &[&str]) -> anyhow::Result<()> {
        for (name, _) in &self.entries {
            if !known.contains(&name.as_str()) {
                bail!(
                    "--gains: {implementation} has no gain `{name}`; it has {}",
                    known.join(", ")
                );
            }
        }
        Ok(())
    }

    /// The text of a gain, if given.
    /// The overrides as `--gains` takes them, in the order given (`k1=0.4,k3=0.2`).
    pub fn to_argument(&self) -> String {
        self.entries.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",")
    }

    pub fn text(&self, name: &str) -> Option<&str> {
        self.entries.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    /// A gain read as a single-float literal.
    pub fn single(&self, name: &str) -> Option<f32> {
        self.text(name).map(|t| t.parse().expect("validated"))
    }

    /// A gain read as a double literal.
    pub fn wide(&self, name: &str) -> Option<f64> {
        self.text(name).map(|t| t.parse().expect("validated"))
    }

    /// The overrides as the original of `profile` reads them: the one meaning of a partial
    /// override, which every implementation of the profile (its port, its reference, an
    /// outside program claiming it) runs. The LISP's `angle-error-gain` is its roll, pitch
    /// and heading gain at once (`initialize-filter`; `run_filter.lisp` then sets the heading
    /// gain when K2 is given), so in the `lisp` profile a K1 given without K2 sets K2 to it,
    /// written out here; the C++'s `#define`s and the clean profile read each gain alone.
    pub fn as_read_by(&self, profile: sans_reference::Profile) -> GainOverrides {
        let mut resolved = self.clone();
        if profile == sans_reference::Profile::Lisp && self.text("k2").is_none() {
            if let Some(k1) = self.text("k1") {
                resolved.entries.push(("k2".to_string(), k1.to_string()));
            }
        }
        resolved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lisp_k1_without_k2_is_its_heading_gain_too_and_nowhere_else() {
        use sans_reference::Profile;
        let read = |text: &str, profile| GainOverrides::parse(text).unwrap().as_read_by(profile);
        assert_eq!(read("k1=0.3", Profile::Lisp).to_argument(), "k1=0.3,k2=0.3");
        assert_eq!(read("k1=0.3,k2=0.1", Profile::Lisp).to_argument(), "k1=0.3,k2=0.1");
        assert_eq!(read("k2=0.1", Profile::Lisp).to_argument(), "k2=0.1");
        assert_eq!(read("k3=0.2", Profile::Lisp).to_argument(), "k3=0.2");
        for profile in [Profile::Cpp, Profile::Clean] {
            assert_eq!(read("k1=0.3", profile).to_argument(), "k1=0.3");
        }
    }

    #[test]
    fn parses_and_rejects() {
        let g = GainOverrides::parse("k1=0.6, k4=0.7").unwrap();
        assert_eq!(g.single("k1"), Some(0.6f32));
        assert_eq!(g.wide("k4"), Some(0.7));
        assert!(g.check_known("cpp-new", &["k1", "k2", "k3", "k4"]).is_ok());
        let e = |t: &str| GainOverrides::parse(t).unwrap_err().to_string();
        assert!(e("k9=1").contains("unknown gain `k9`"));
        assert!(e("k1").contains("expected name=value"));
        assert!(e("k1=x").contains("expected a finite number"));
        assert!(e("k1=nan").contains("expected a finite number"));
        assert!(e("k1=-1").contains("out of range"));
        assert!(e("k1=21").contains("out of range"));
        assert!(e("k1=1,k1=2").contains("twice"));
        assert!(GainOverrides::parse("kb=1")
            .unwrap()
            .check_known("cpp-new", &["k1"])
            .unwrap_err()
            .to_string()
            .contains("cpp-new has no gain `kb`"));
    }
}
