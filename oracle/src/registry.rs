//! The one registry: every implementation id declared once, with everything known about it —
//! what it is (a literal port, the reference with a profile, a program outside the suite),
//! what it is made of, the implementation it must agree with and the tolerance class of that
//! pair, the gains it takes and the extra outputs it writes. CLI parsing, `check`'s pairs, the
//! ladder, the negative controls and the snapshots all read it.

use std::path::{Path, PathBuf};
use std::sync::{LazyLock, Mutex};

use sans_reference::{Profile, Semantics, Variant};

use crate::implementations::outside::{self, Declaration};
use crate::implementations::{
    claimed_columns, reference_base, reference_id, CppPort, Implementation, LispPort, Reference,
};
use crate::io::manifest::{GainSet, Manifest};
use crate::io::states::{Columns, Precision};
use crate::tolerance_class::ToleranceClass;

/// The language of a literal port.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Language {
    /// navigation-filter.cl (thesis Appendix B).
    Lisp,
    /// postfish.cpp, postnav.cpp, postins.cpp (thesis Appendix C).
    Cpp,
}

impl Language {
    /// As the thesis's captions name it.
    pub fn caption_name(self) -> &'static str {
        match self {
            Language::Lisp => "LISP",
            Language::Cpp => "C++",
        }
    }
}

/// What an id runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A literal port of the thesis's code.
    Port(Language, Variant),
    /// The idiomatic reimplementation with one profile's switches.
    Reference(Variant, Profile),
    /// A program outside the suite, declared in `implementations.toml` (`exec:NAME`).
    Outside(Declaration),
}

/// The makings of an implementation, from which the oracle names the known differences of any
/// pair and walks the ladder one difference at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Makeup {
    pub semantics: Semantics,
    pub variant: Variant,
    pub precision: Precision,
    /// Whose default gains it starts from.
    pub defaults: Profile,
    /// The C++ rounds its matrices to float.
    pub float_matrices: bool,
}

impl Makeup {
    /// The reference with `profile`'s switches, in the profile's float type.
    pub fn of_profile(variant: Variant, profile: Profile) -> Makeup {
        let precision =
            if profile == Profile::Lisp { Precision::Single } else { Precision::Double };
        Makeup {
            semantics: Semantics::of(profile),
            variant,
            precision,
            defaults: profile,
            float_matrices: false,
        }
    }
}

/// The extra outputs an implementation can write beside its state rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Writes {
    /// The C++ `postScrp` script (`sans run --script`).
    pub script: bool,
    /// The LISP `estimate.dat` (`sans run --estimate`).
    pub estimate: bool,
}

/// Everything known about one id.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub id: String,
    pub summary: String,
    pub source: Source,
    pub makeup: Makeup,
    /// The implementation this one must agree with, and the tolerance class of that pair.
    pub twin: Option<(String, ToleranceClass)>,
    pub gain_names: &'static [&'static str],
    pub writes: Writes,
    /// The state columns it keeps and must write on every row: its original's (a port, or
    /// an outside implementation by the profile it claims), every column for the reference.
    pub columns: Columns,
}

impl Entry {
    /// A literal port, which must agree with the reference in its own profile.
    fn port(id: &str, language: Language, variant: Variant) -> Entry {
        let (profile, file, writes) = match language {
            Language::Lisp => {
                (Profile::Lisp, "navigation-filter.cl", Writes { estimate: true, script: false })
            }
            Language::Cpp => {
                (Profile::Cpp, "postfish/postnav/postins", Writes { script: true, estimate: false })
            }
        };
        let class = ToleranceClass::claimed_by(profile);
        let makeup = Makeup {
            float_matrices: language == Language::Cpp,
            ..Makeup::of_profile(variant, profile)
        };
        Entry {
            id: id.into(),
            summary: format!("literal port of {file}, {} variant", variant_word(variant)),
            source: Source::Port(language, variant),
            makeup,
            twin: Some((reference_id(variant, profile), class)),
            gain_names: if language == Language::Lisp {
                crate::io::gains::LISP_GAINS
            } else {
                crate::io::gains::CPP_GAINS
            },
            writes,
            columns: claimed_columns(profile),
        }
    }

    /// The reference with a profile.
    fn reference(variant: Variant, profile: Profile) -> Entry {
        Entry {
            id: reference_id(variant, profile),
            summary: format!(
                "the idiomatic reference, {} variant, {} profile",
                variant_word(variant),
                profile.name()
            ),
            source: Source::Reference(variant, profile),
            makeup: Makeup::of_profile(variant, profile),
            twin: None,
            gain_names: crate::io::gains::LISP_GAINS,
            writes: Writes::default(),
            columns: Columns::ALL,
        }
    }

    /// A program outside the suite, which must agree with the reference profile it claims.
    pub fn outside(declaration: Declaration) -> Entry {
        let makeup = Makeup {
            precision: declaration.class.precision(),
            float_matrices: declaration.class == ToleranceClass::DoubleWithFloatMatrices,
            ..Makeup::of_profile(declaration.variant, declaration.profile)
        };
        Entry {
            id: format!("{}{}", outside::PREFIX, declaration.name),
            summary: format!(
                "outside implementation `{}` ({})",
                declaration.command.join(" "),
                declaration.declared_in.display()
            ),
            twin: Some((reference_id(declaration.variant, declaration.profile), declaration.class)),
            makeup,
            gain_names: declaration.gain_names,
            writes: Writes::default(),
            columns: claimed_columns(declaration.profile),
            source: Source::Outside(declaration),
        }
    }

    /// A fresh implementation of this entry.
    pub fn construct(&self) -> Box<dyn Implementation> {
        match &self.source {
            Source::Port(Language::Lisp, variant) => {
                Box::new(LispPort { variant: *variant, id: self.id.clone() })
            }
            Source::Port(Language::Cpp, variant) => {
                Box::new(CppPort { variant: *variant, id: self.id.clone() })
            }
            Source::Reference(variant, profile) => Box::new(Reference::new(*variant, *profile)),
            Source::Outside(declaration) => Box::new(outside::Outside(declaration.clone())),
        }
    }

    /// The language of a literal port.
    pub fn language(&self) -> Option<Language> {
        match self.source {
            Source::Port(language, _) => Some(language),
            _ => None,
        }
    }
}

fn variant_word(variant: Variant) -> &'static str {
    match variant {
        Variant::New => "new",
        Variant::Original => "original",
    }
}

/// Every built-in id (docs/DESIGN.md), declared here and nowhere else.
static BUILT_IN: LazyLock<Vec<Entry>> = LazyLock::new(|| {
    use Variant::{New, Original};
    let mut entries = vec![
        Entry::port("lisp-new", Language::Lisp, New),
        Entry::port("lisp-old", Language::Lisp, Original),
        Entry::port("cpp-new", Language::Cpp, New),
        Entry::port("cpp-old", Language::Cpp, Original),
    ];
    for variant in [New, Original] {
        for profile in [Profile::Lisp, Profile::Cpp, Profile::Clean] {
            entries.push(Entry::reference(variant, profile));
        }
    }
    entries
});

/// The outside implementations' declaration file and its entries, read once.
static OUTSIDE: Mutex<Option<(PathBuf, &'static [Entry])>> = Mutex::new(None);

/// Reads the outside implementations from `path` (`--implementations`); without a call, the
/// first `exec:` id reads `implementations.toml` in the current folder.
pub fn declare_outside(path: &Path) -> anyhow::Result<()> {
    let entries: Vec<Entry> =
        outside::read_declarations(path)?.into_iter().map(Entry::outside).collect();
    *OUTSIDE.lock().expect("not poisoned") = Some((path.to_path_buf(), Vec::leak(entries)));
    Ok(())
}

fn outside_entries() -> anyhow::Result<&'static [Entry]> {
    if OUTSIDE.lock().expect("not poisoned").is_none() {
        let default = Path::new(outside::DEFAULT_FILE);
        anyhow::ensure!(default.exists(), "no {} in the current folder declares outside implementations (or give --implementations FILE)", outside::DEFAULT_FILE);
        declare_outside(default)?;
    }
    Ok(OUTSIDE.lock().expect("not poisoned").as_ref().map(|o| o.1).unwrap_or_default())
}

/// Every built-in entry, ports first.
pub fn built_in() -> &'static [Entry] {
    &BUILT_IN
}

/// Every built-in id.
pub fn ids() -> impl Iterator<Item = &'static str> {
    built_in().iter().map(|e| e.id.as_str())
}

/// The literal ports.
pub fn ports() -> impl Iterator<Item = &'static Entry> {
    built_in().iter().filter(|e| matches!(e.source, Source::Port(..)))
}

/// The implementations a gain set's snapshots pin: those it names, or every port.
pub fn snapshot_ids(set: &GainSet) -> Vec<&str> {
    if set.impls.is_empty() {
        ports().map(|e| e.id.as_str()).collect()
    } else {
        set.impls.iter().map(String::as_str).collect()
    }
}

/// Every gain set's `impls` names ports only: its snapshots are the literal ports'.
pub fn check_snapshot_ids(manifest: &Manifest) -> anyhow::Result<()> {
    let ports: Vec<&str> = ports().map(|e| e.id.as_str()).collect();
    for set in &manifest.gains {
        for id in &set.impls {
            anyhow::ensure!(
                ports.contains(&id.as_str()),
                "`{}`: impls: expected one of {}, found `{id}`",
                set.name,
                ports.join(", ")
            );
        }
    }
    Ok(())
}

/// The id without a negative control's `!NAME`.
pub fn honest(id: &str) -> &str {
    id.split('!').next().unwrap_or(id)
}

/// The entry of an id (a negative control's is its reference's); `exec:NAME` reads the
/// declarations.
pub fn entry(id: &str) -> anyhow::Result<&'static Entry> {
    let id = honest(id);
    if let Some(name) = id.strip_prefix(outside::PREFIX) {
        let entries = outside_entries()?;
        return entries.iter().find(|e| e.id == id).ok_or_else(|| {
            let known: Vec<&str> = entries.iter().map(|e| e.id.as_str()).collect();
            anyhow::anyhow!(
                "no outside implementation `{name}` is declared (declared: {})",
                if known.is_empty() { "none".to_string() } else { known.join(", ") }
            )
        });
    }
    if let Some(base) =
        [Variant::New, Variant::Original].map(reference_base).into_iter().find(|b| *b == id)
    {
        anyhow::bail!("`{base}` needs a profile: `{base}:lisp`, `{base}:cpp` or `{base}:clean` (or --profile)");
    }
    built_in().iter().find(|e| e.id == id).ok_or_else(|| {
        anyhow::anyhow!(
            "unknown implementation `{id}`; known: {}, or exec:NAME",
            ids().collect::<Vec<_>>().join(", ")
        )
    })
}

/// The entry of a built-in id that is known to exist.
pub fn known(id: &str) -> &'static Entry {
    built_in().iter().find(|e| e.id == id).unwrap_or_else(|| panic!("`{id}` is not a built-in id"))
}

/// The id of the built-in entry with this source.
pub fn id_of(source: &Source) -> &'static str {
    built_in()
        .iter()
        .find(|e| &e.source == source)
        .map(|e| e.id.as_str())
        .expect("every port and profile is registered")
}

/// Looks an implementation up by id: a registered id or `exec:NAME` (a negative control,
/// `ref-new:lisp!NAME`, is a wrong filter built on the tolerances: `negative::lookup`).
pub fn lookup(id: &str) -> anyhow::Result<Box<dyn Implementation>> {
    anyhow::ensure!(
        !id.contains('!'),
        "`{id}` is a negative control: resolved by `negative::lookup`, not the registry"
    );
    Ok(entry(id)?.construct())
}

/// The reference a registered reference id names (`ref-new:lisp` and the like).
pub fn reference(id: &str) -> Option<Reference> {
    match entry(id).ok()?.source {
        Source::Reference(variant, profile) if !id.contains('!') => {
            Some(Reference::new(variant, profile))
        }
        _ => None,
    }
}

/// Every pair of built-in ids that must agree, with its tolerance class: each entry with its
/// twin.
pub fn must_agree_pairs() -> Vec<(&'static str, &'static str, ToleranceClass)> {
    built_in()
        .iter()
        .filter_map(|e| {
            e.twin.as_ref().map(|(twin, class)| (e.id.as_str(), known(twin).id.as_str(), *class))
        })
        .collect()
}

/// The tolerance class of a pair that must agree, if it is one. A negative control stands in
/// for its reference and must agree as it would (and fail).
pub fn must_agree(a: &str, b: &str) -> Option<ToleranceClass> {
    let twin_of = |x: &str, y: &str| {
        entry(x).ok()?.twin.as_ref().filter(|(twin, _)| twin == honest(y)).map(|t| t.1)
    };
    twin_of(a, b).or_else(|| twin_of(b, a))
}

/// The class to use for any pair: the must-agree class, or the loosest (used to report how far
/// apart a pair that need not agree is).
pub fn class_for(a: &str, b: &str) -> ToleranceClass {
    must_agree(a, b).unwrap_or(ToleranceClass::Single)
}

/// The columns a pair must both write on every row: those both ids keep (none when either is
/// not in the registry, as the ladder's rungs: then only the columns both runs have are
/// compared).
pub fn required_columns(a: &str, b: &str) -> Columns {
    match (entry(a), entry(b)) {
        (Ok(a), Ok(b)) => a.columns.and(b.columns),
        _ => Columns::of(&[]),
    }
}

/// The makeup of an id.
pub fn makeup(id: &str) -> Option<Makeup> {
    entry(id).ok().map(|e| e.makeup)
}

/// The filter variant an id names, if it names one.
pub fn variant_of(id: &str) -> Option<Variant> {
    makeup(id).map(|m| m.variant)
}

/// The variant two runs share, if they share one (the coupling of the current follows it).
pub fn pair_variant(a: &str, b: &str) -> Option<Variant> {
    variant_of(a).filter(|v| variant_of(b) == Some(*v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_id_is_declared_once_and_constructs_itself() {
        let ids: Vec<&str> = ids().collect();
        assert_eq!(ids, built_in().iter().map(|e| e.id.as_str()).collect::<Vec<_>>());
        assert!(ids.len() > ports().count() && ports().count() > 0);
        for id in &ids {
            assert_eq!(ids.iter().filter(|x| *x == id).count(), 1, "{id}");
            assert_eq!(lookup(id).unwrap().id(), *id);
            assert_eq!(entry(id).unwrap().id, *id);
        }
    }

    #[test]
    fn each_port_must_agree_with_its_own_reference_profile() {
        for port in ports() {
            let (twin, class) = port.twin.clone().unwrap();
            let reference = known(&twin);
            assert!(
                matches!(reference.source, Source::Reference(v, _) if v == port.makeup.variant)
            );
            assert_eq!(must_agree(&port.id, &twin), Some(class));
            assert_eq!(must_agree(&twin, &port.id), Some(class));
            assert_eq!(class.precision(), port.makeup.precision);
        }
        assert_eq!(must_agree_pairs().len(), ports().count());
        assert_eq!(
            must_agree("ref-new:lisp!OneSampleLate", "lisp-new"),
            Some(ToleranceClass::Single)
        );
        assert_eq!(must_agree("lisp-new", "cpp-new"), None);
        assert_eq!(must_agree("lisp-new", "ref-old:lisp"), None);
    }

    /// What an entry is made of follows its language and variant: the C++ rounds its
    /// matrices to float and takes the C++'s gains, the LISP neither; the summaries name both.
    #[test]
    fn makeups_gains_and_summaries_follow_the_language_and_variant() {
        let (lisp, cpp) = (known("lisp-new"), known("cpp-old"));
        assert!(!lisp.makeup.float_matrices && cpp.makeup.float_matrices);
        assert_eq!(
            (lisp.gain_names, cpp.gain_names),
            (crate::io::gains::LISP_GAINS, crate::io::gains::CPP_GAINS)
        );
        assert_eq!(lisp.summary, "literal port of navigation-filter.cl, new variant");
        assert_eq!(cpp.summary, "literal port of postfish/postnav/postins, original variant");
        assert_eq!(
            known("ref-old:clean").summary,
            "the idiomatic reference, original variant, clean profile"
        );
    }

    /// `--implementations FILE` declares the outside implementations: each one's makeup is
    /// its declared float class's, its twin the reference profile it claims, and an id it
    /// does not declare is named with those it does.
    #[test]
    fn outside_implementations_are_read_from_their_declarations() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("implementations.toml");
        let declare = |name: &str, profile: &str, variant: &str, float: &str| {
            format!("[[implementation]]\nname = \"{name}\"\ncommand = [\"true\"]\nprofile = \"{profile}\"\nvariant = \"{variant}\"\nfloat = \"{float}\"\n")
        };
        std::fs::write(
            &file,
            declare("unit-a", "cpp", "new", "double-with-float-matrices")
                + &declare("unit-b", "lisp", "original", "single"),
        )
        .unwrap();
        declare_outside(&file).unwrap();
        let a = entry("exec:unit-a").unwrap();
        assert_eq!((a.makeup.precision, a.makeup.float_matrices), (Precision::Double, true));
        assert_eq!(
            a.twin,
            Some(("ref-new:cpp".to_string(), ToleranceClass::DoubleWithFloatMatrices))
        );
        let b = entry("exec:unit-b").unwrap();
        assert_eq!(
            (b.makeup.precision, b.makeup.float_matrices, b.makeup.variant),
            (Precision::Single, false, Variant::Original)
        );
        assert_eq!(b.twin, Some(("ref-old:lisp".to_string(), ToleranceClass::Single)));
        // Each must write the columns of the original its profile names.
        assert_eq!(a.columns, claimed_columns(Profile::Cpp));
        assert_eq!(required_columns("exec:unit-b", "ref-old:lisp"), claimed_columns(Profile::Lisp));
        let unknown = entry("exec:unit-c").unwrap_err().to_string();
        assert!(unknown.contains("no outside implementation `unit-c` is declared (declared: exec:unit-a, exec:unit-b)"), "{unknown}");
    }

    /// What each id must write: a port its original's columns, the reference every column;
    /// a pair both sides' common columns, none for an id the registry does not know.
    #[test]
    fn each_id_declares_the_columns_it_writes() {
        assert_eq!(known("lisp-old").columns, claimed_columns(Profile::Lisp));
        assert_eq!(known("cpp-new").columns, claimed_columns(Profile::Cpp));
        assert_eq!(known("ref-new:clean").columns, Columns::ALL);
        assert!(!known("lisp-new").columns.contains(crate::io::states::column::DEPTH));
        assert!(!known("cpp-new").columns.contains(crate::io::states::column::BIAS_P));
        assert_eq!(required_columns("lisp-new", "ref-new:lisp"), claimed_columns(Profile::Lisp));
        assert_eq!(
            required_columns("ref-new:cpp!OneSampleLate", "cpp-new"),
            claimed_columns(Profile::Cpp)
        );
        assert!(required_columns("x", "lisp-new").is_empty());
        // Every built-in writes exactly the columns it declares, on every row.
        let mission = crate::io::mission::Mission::from_fn(20, |k| {
            crate::io::mission::level_record(k as f64 * 0.1, k % 10 == 0)
        });
        let gains = crate::io::gains::GainOverrides::default();
        for e in built_in() {
            let run = e.construct().run(&mission, &gains, Default::default()).unwrap();
            for row in &run.states.rows {
                let written: Vec<usize> = (0..15).filter(|&c| row.values[c].is_some()).collect();
                assert_eq!(Columns::of(&written), e.columns, "{}", e.id);
            }
        }
    }

    #[test]
    fn variants_and_errors() {
        assert_eq!(variant_of("lisp-new"), Some(Variant::New));
        assert_eq!(variant_of("ref-old:cpp!K3OffSubmerged"), Some(Variant::Original));
        assert_eq!(variant_of("previous"), None);
        assert!(lookup("ref-new").err().unwrap().to_string().contains("needs a profile"));
        assert!(lookup("nope")
            .err()
            .unwrap()
            .to_string()
            .contains("unknown implementation `nope`"));
    }
}
