//! What each implementation is made of — its switches, variant, float type and default gains —
//! so that the oracle can name the known differences of any pair, and walk the ladder from the
//! C++ to the LISP one named difference at a time.

use sans_reference::{Profile, Semantics, Variant};

use crate::implementations::{Implementation, Reference, Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::states::Precision;
use crate::judge::compare::{compare_runs, PairResult};
use crate::registry::{id_of, lookup, makeup, Language, Source};
use crate::tolerance_class::ToleranceClass;

/// One structural switch: its name, the quirks it stands for, and how to read and set it.
pub struct Switch {
    pub name: &'static str,
    pub quirks: &'static str,
    pub get: fn(&Semantics) -> String,
    pub copy: fn(&mut Semantics, &Semantics),
}

/// Every switch, in ladder order.
pub const SWITCHES: [Switch; 7] = [
    Switch {
        name: "start",
        quirks: "C4 vs L15/L7b",
        get: |s| format!("{:?}", s.start),
        copy: |s, t| s.start = t.start,
    },
    Switch {
        name: "gps_record",
        quirks: "C7 vs L7a",
        get: |s| format!("{:?}", s.gps_record),
        copy: |s, t| s.gps_record = t.gps_record,
    },
    Switch {
        name: "rate_scaling",
        quirks: "C3",
        get: |s| format!("{:?}", s.rate_scaling),
        copy: |s, t| s.rate_scaling = t.rate_scaling,
    },
    Switch {
        name: "attitude_for_translation",
        quirks: "C5 vs L5",
        get: |s| format!("{:?}", s.attitude_for_translation),
        copy: |s, t| s.attitude_for_translation = t.attitude_for_translation,
    },
    Switch {
        name: "position_integration",
        quirks: "C6 vs L5",
        get: |s| format!("{:?}", s.position_integration),
        copy: |s, t| s.position_integration = t.position_integration,
    },
    Switch {
        name: "inclination",
        quirks: "C8 vs L8",
        get: |s| format!("{:?}", s.inclination),
        copy: |s, t| s.inclination = t.inclination,
    },
    Switch {
        name: "heading_innovation",
        quirks: "L11",
        get: |s| format!("{:?}", s.heading_innovation),
        copy: |s, t| s.heading_innovation = t.heading_innovation,
    },
];

/// The known differences of two implementations, each named.
pub fn known_differences(a: &str, b: &str, gains: &GainOverrides) -> Vec<String> {
    let (Some(ma), Some(mb)) = (makeup(a), makeup(b)) else { return vec![] };
    let mut out = vec![];
    if ma.variant != mb.variant {
        out.push(format!(
            "variant: {:?} vs {:?} (where the current enters, chapter III C.2)",
            ma.variant, mb.variant
        ));
    }
    for s in &SWITCHES {
        let (x, y) = ((s.get)(&ma.semantics), (s.get)(&mb.semantics));
        if x != y {
            out.push(format!("{}: {x} vs {y} ({})", s.name, s.quirks));
        }
    }
    if ma.defaults != mb.defaults && !(gains.text("k1").is_some() && gains.text("k2").is_some()) {
        out.push(
            "default gains: K1 = K2 = .6 (*filter-parameter-list*) vs 1.0 (toetypes.h) (L6a vs C1)"
                .into(),
        );
    }
    if ma.precision != mb.precision {
        out.push(format!("float type: {:?} vs {:?} (L1)", ma.precision, mb.precision));
    }
    if ma.float_matrices != mb.float_matrices {
        out.push(
            "float matrices and trigonometric locals in the C++ (C2), left to the tolerance".into(),
        );
    }
    out
}

/// One rung of the ladder and its comparison with the rung before.
pub struct Rung {
    pub label: String,
    /// What changed from the previous rung.
    pub change: String,
    pub comparison: Option<PairResult>,
    /// Whether a difference beyond tolerance is attributed to `change` (a switch), or is
    /// unexplained (a port against its reference profile).
    pub explained_by_change: bool,
}

/// Walks from `cpp-{v}` to `lisp-{v}`. The gains given apply to every rung.
pub fn ladder(
    mission: &Mission,
    gains: &GainOverrides,
    variant: Variant,
) -> anyhow::Result<Vec<Rung>> {
    let run = |i: &dyn Implementation| i.run(mission, gains, RunOptions::default());
    let cpp = id_of(&Source::Port(Language::Cpp, variant));
    let mut climb = Climb {
        mission,
        gains: with_defaults(gains, Profile::Cpp)?,
        previous: (cpp.to_string(), run(lookup(cpp)?.as_ref())?),
        rungs: vec![],
    };
    climb.rungs.push(Rung {
        label: cpp.to_string(),
        change: "the literal C++ port".into(),
        comparison: None,
        explained_by_change: false,
    });
    let mut current = Reference::new(variant, Profile::Cpp);
    let change = "the reference, C++ semantics, f64 (C2's float rounding left to the tolerance)";
    climb.push(
        current.id(),
        change.into(),
        run(&current)?,
        ToleranceClass::DoubleWithFloatMatrices,
        false,
    );
    switch_rungs(&mut climb, &mut current, gains, &run)?;
    current.precision = Precision::Single;
    climb.push(
        crate::implementations::reference_id(variant, Profile::Lisp),
        "float type: f64 → f32 (L1)".into(),
        run(&current)?,
        ToleranceClass::Single,
        true,
    );
    let lisp = id_of(&Source::Port(Language::Lisp, variant));
    climb.push(
        lisp.to_string(),
        "the literal LISP port".into(),
        run(lookup(lisp)?.as_ref())?,
        ToleranceClass::Single,
        false,
    );
    Ok(climb.rungs)
}

/// The ladder so far, and the run of its top rung.
/// The switches from C++ to LISP semantics one at a time, then the LISP's default gains
/// unless both K1 and K2 are given.
fn switch_rungs(
    climb: &mut Climb,
    current: &mut Reference,
    gains: &GainOverrides,
    run: &dyn Fn(&dyn Implementation) -> anyhow::Result<Run>,
) -> anyhow::Result<()> {
    let target = Semantics::of(Profile::Lisp);
    for s in &SWITCHES {
        let (before, after) = ((s.get)(&current.semantics), (s.get)(&target));
        if before != after {
            (s.copy)(&mut current.semantics, &target);
            climb.push(
                format!("+ {} = {after}", s.name),
                format!("switch {}: {before} → {after} ({})", s.name, s.quirks),
                run(current)?,
                ToleranceClass::Double,
                true,
            );
        }
    }
    if !(gains.text("k1").is_some() && gains.text("k2").is_some()) {
        current.profile = Profile::Lisp;
        climb.gains = with_defaults(gains, Profile::Lisp)?;
        climb.push(
            "+ gains of *filter-parameter-list*".into(),
            "default gains: K1 = K2 = 1.0 → .6 (C1 vs L6a)".into(),
            run(current)?,
            ToleranceClass::Double,
            true,
        );
    }
    Ok(())
}

struct Climb<'a> {
    mission: &'a Mission,
    /// Every gain of the rung on top (the tolerance's feedback).
    gains: GainOverrides,
    previous: (String, Run),
    rungs: Vec<Rung>,
}

impl Climb<'_> {
    /// A rung on top, compared with the one below; a rung whose change explains a difference
    /// calls the one below `previous`, as the ladder prints it.
    fn push(
        &mut self,
        label: String,
        change: String,
        next: Run,
        class: ToleranceClass,
        explained_by_change: bool,
    ) {
        let below = if explained_by_change { "previous" } else { self.previous.0.as_str() };
        let comparison = compare_runs(
            (below, &self.previous.1),
            (&label, &next),
            class,
            &self.gains,
            self.mission,
        );
        self.rungs.push(Rung {
            label: label.clone(),
            change,
            comparison: Some(comparison),
            explained_by_change,
        });
        self.previous = (label, next);
    }
}

/// The gains given, each one not given made explicit as `profile`'s default.
fn with_defaults(gains: &GainOverrides, profile: Profile) -> anyhow::Result<GainOverrides> {
    let gains = &gains.as_read_by(profile);
    let d = sans_reference::Gains::<f64>::defaults(profile);
    let given = gains.to_argument();
    let missing = [("k1", d.k1), ("k2", d.k2), ("k3", d.k3), ("k4", d.k4), ("kb", d.kb)]
        .into_iter()
        .filter(|(name, _)| gains.text(name).is_none());
    let filled: Vec<String> = std::iter::once(given)
        .filter(|g| !g.is_empty())
        .chain(missing.map(|(name, value)| format!("{name}={value}")))
        .collect();
    GainOverrides::parse(&filled.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_gains_are_a_known_difference_only_where_they_differ_and_apply() {
        let says = |a: &str, b: &str, gains: &str| {
            let gains = GainOverrides::parse(gains).unwrap();
            known_differences(a, b, &gains).iter().any(|d| d.starts_with("default gains"))
        };
        assert!(says("lisp-new", "cpp-new", ""));
        assert!(says("lisp-new", "cpp-new", "k1=0.3"), "K2 still each side's default");
        assert!(!says("lisp-new", "cpp-new", "k1=0.3,k2=0.3"), "both given: the same gains");
        assert!(!says("lisp-new", "lisp-old", ""), "the same defaults");
        assert!(!says("cpp-new", "ref-old:cpp", ""));
        let variant = known_differences("lisp-new", "lisp-old", &GainOverrides::default());
        assert_eq!(variant.len(), 1, "{variant:?}");
        assert!(variant[0].starts_with("variant: New vs Original"), "{variant:?}");
    }

    #[test]
    fn a_rungs_gains_are_the_given_ones_and_its_profiles_defaults() {
        let g = with_defaults(&GainOverrides::parse("k2=0.3").unwrap(), Profile::Cpp).unwrap();
        assert_eq!(g.to_argument(), "k2=0.3,k1=1,k3=0.5,k4=0.7,kb=0");
        let g = with_defaults(&GainOverrides::default(), Profile::Lisp).unwrap();
        assert_eq!((g.text("k1"), g.text("k2")), (Some("0.6"), Some("0.6")));
        let all = GainOverrides::parse("k1=0.1,k2=0.2,k3=0.3,k4=0.4,kb=0.5").unwrap();
        assert_eq!(with_defaults(&all, Profile::Cpp).unwrap(), all);
    }
}
