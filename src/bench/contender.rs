//! The contenders of `pipov bench`, by name, and the one pure function that says what each runs:
//! the command lines, in the order and concurrency they run in. Nothing here starts a process.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::plan::marks::Marks;
use crate::run::{self, Invocation};

/// How many POV-Ray processes the frame-parallel peer runs at once (`xargs -P4`).
pub const XARGS_AT_ONCE: usize = 4;

/// One way of rendering the scene that `pipov bench` times and compares.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Contender {
    /// `povray SCENE [opts]`, as a user runs it (all threads).
    Stock,
    /// `povray SCENE [opts] +WT1`: the exactness reference.
    StockWt1,
    /// One `povray ... +SFn +EFn +WT1` per frame, four at a time (`seq | xargs -P4`).
    Xargs,
    /// `pipov render --mode complete`.
    Complete,
    /// `pipov render` (its default mode).
    Auto,
    /// `pipov render --mode incremental` with a marking strategy (`incremental:NAME` for each
    /// of `plan::marks::Marks::ALL`).
    Incremental(Marks),
    /// A pipov contender run by the `--against` binary, with the very command line this binary
    /// gets: its twin, named `NAME@against` ([`Contender::twin`] makes one).
    Against(Box<Contender>),
}

/// What a twin's name adds to its contender's.
pub const AGAINST_SUFFIX: &str = "@against";

impl Contender {
    /// Every contender, in the order they run in a round.
    pub fn all() -> Vec<Contender> {
        let mut all = vec![
            Contender::Stock,
            Contender::StockWt1,
            Contender::Xargs,
            Contender::Complete,
            Contender::Auto,
        ];
        all.extend(Marks::ALL.map(Contender::Incremental));
        all
    }

    /// Every valid name, for messages.
    pub fn names() -> Vec<String> {
        Contender::all().iter().map(Contender::to_string).collect()
    }

    /// The contender of this name; an unknown name is named in the error with the valid ones.
    pub fn parse(name: &str) -> Result<Contender, String> {
        Contender::all()
            .into_iter()
            .find(|c| c.to_string() == name.trim())
            .ok_or_else(|| {
                format!(
                    "unknown contender '{}': the contenders are {}",
                    name.trim(),
                    Contender::names().join(", ")
                )
            })
    }

    /// A comma-separated list of names, each once, in the order given.
    pub fn parse_list(list: &str) -> Result<Vec<Contender>, String> {
        let mut out: Vec<Contender> = Vec::new();
        for name in list.split(',').filter(|n| !n.trim().is_empty()) {
            let c = Contender::parse(name)?;
            if !out.contains(&c) {
                out.push(c);
            }
        }
        if out.is_empty() {
            return Err(format!(
                "no contenders named: give some of {}",
                Contender::names().join(", ")
            ));
        }
        Ok(out)
    }

    /// Whether its frames must equal the reference's (`stock` with several threads is not
    /// repeatable, and an approximate strategy may differ by design).
    pub fn meant_exact(&self) -> bool {
        match self {
            Contender::Complete | Contender::Auto => true,
            Contender::Incremental(m) => m.is_exact(),
            Contender::Against(c) => c.meant_exact(),
            // The reference itself, and stock's own runs, are measured, not held to it.
            Contender::Stock | Contender::StockWt1 | Contender::Xargs => false,
        }
    }

    /// Whether it is a `pipov render` run (which writes a run report).
    pub fn is_pipov(&self) -> bool {
        matches!(
            self,
            Contender::Complete
                | Contender::Auto
                | Contender::Incremental(_)
                | Contender::Against(_)
        )
    }

    /// The same pipov contender run by the `--against` binary; none for a stock contender or a
    /// twin.
    pub fn twin(&self) -> Option<Contender> {
        match self {
            Contender::Against(_) => None,
            c if c.is_pipov() => Some(Contender::Against(Box::new(c.clone()))),
            _ => None,
        }
    }

    /// The name of its directory under the bench's output directory (no `:` or `@` in paths
    /// POV-Ray is given: `incremental:exact@against` is `incremental-exact-against`).
    pub fn slug(&self) -> String {
        self.to_string().replace([':', '@'], "-")
    }
}

/// The contenders as the bench runs them: with `against`, each pipov contender followed by its
/// twin; each once.
pub fn with_twins(contenders: &[Contender], against: bool) -> Vec<Contender> {
    let mut out: Vec<Contender> = Vec::new();
    for c in contenders {
        let twin = c.twin().filter(|_| against);
        for c in std::iter::once(c.clone()).chain(twin) {
            if !out.contains(&c) {
                out.push(c);
            }
        }
    }
    out
}

/// The indices of `contenders` in the order they run in round `round` (the first is 1): as
/// listed, but each contender and the twin right after it swap places in every even round, so
/// that a machine that drifts over the run favours neither binary.
pub fn round_order(contenders: &[Contender], round: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..contenders.len()).collect();
    if round.is_multiple_of(2) {
        let mut i = 0;
        while i + 1 < contenders.len() {
            match contenders[i].twin() == Some(contenders[i + 1].clone()) {
                true => {
                    order.swap(i, i + 1);
                    i += 2;
                }
                false => i += 1,
            }
        }
    }
    order
}

impl fmt::Display for Contender {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Contender::Stock => f.write_str("stock"),
            Contender::StockWt1 => f.write_str("stock-wt1"),
            Contender::Xargs => f.write_str("xargs"),
            Contender::Complete => f.write_str("complete"),
            Contender::Auto => f.write_str("auto"),
            Contender::Incremental(s) => write!(f, "incremental:{s}"),
            Contender::Against(c) => write!(f, "{c}{AGAINST_SUFFIX}"),
        }
    }
}

/// `pipov render`'s arguments that choose a marking strategy: none for the default one.
pub fn strategy_args(marks: Marks) -> Vec<String> {
    match marks == Marks::default() {
        true => Vec::new(),
        false => vec!["--marks".into(), marks.name().into()],
    }
}

/// What every contender's command lines share.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The POV-Ray binary, looked up.
    pub povray: PathBuf,
    /// The pipov binary (this one).
    pub pipov: PathBuf,
    /// The other pipov binary (`--against`), which the twins run.
    pub against: Option<PathBuf>,
    /// The directory every run starts in (the one `pipov bench` was started in).
    pub cwd: PathBuf,
    /// The user's POV-Ray arguments, verbatim.
    pub povray_args: Vec<String>,
    /// The frames of the animation (empty for a still).
    pub frames: Vec<i64>,
}

/// The processes one run of a contender starts: `at_once` at a time, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Launch {
    pub invocations: Vec<Invocation>,
    pub at_once: usize,
    /// The frame each invocation renders, where it renders one (the frame-parallel peer).
    pub frames: Vec<Option<i64>>,
}

/// The command lines of one run of `contender`, writing its frames into `out_dir` and, for a
/// pipov contender, its run report to `report`.
pub fn launch(contender: &Contender, setup: &Setup, out_dir: &Path, report: &Path) -> Launch {
    let stock = |single_thread| {
        run::stock_invocation(
            &setup.povray,
            &setup.cwd,
            &setup.povray_args,
            out_dir,
            single_thread,
        )
    };
    let one = |inv| Launch {
        invocations: vec![inv],
        at_once: 1,
        frames: vec![None],
    };
    match contender {
        Contender::Stock => one(stock(false)),
        Contender::StockWt1 => one(stock(true)),
        Contender::Xargs if setup.frames.is_empty() => one(stock(true)),
        Contender::Xargs => Launch {
            invocations: setup
                .frames
                .iter()
                .map(|n| {
                    let mut inv = stock(true);
                    inv.args.push(format!("+SF{n}"));
                    inv.args.push(format!("+EF{n}"));
                    inv
                })
                .collect(),
            at_once: XARGS_AT_ONCE,
            frames: setup.frames.iter().map(|&n| Some(n)).collect(),
        },
        Contender::Against(c) => {
            // This binary's very command line: an older pipov may not know options added since.
            let mut l = launch(c, setup, out_dir, report);
            let other = setup
                .against
                .as_ref()
                .expect("twins run only with --against");
            for inv in &mut l.invocations {
                inv.program = other.clone();
            }
            l
        }
        Contender::Complete | Contender::Auto | Contender::Incremental(_) => {
            let mut args: Vec<String> = vec!["render".into()];
            match contender {
                Contender::Complete => args.extend(["--mode".into(), "complete".into()]),
                Contender::Incremental(s) => {
                    args.extend(["--mode".into(), "incremental".into()]);
                    args.extend(strategy_args(*s));
                }
                _ => {}
            }
            args.extend([
                "--quiet".into(),
                "--povray".into(),
                setup.povray.to_string_lossy().into_owned(),
                "--report".into(),
                report.to_string_lossy().into_owned(),
                "--".into(),
            ]);
            args.extend(setup.povray_args.iter().cloned());
            let mut out = out_dir.to_string_lossy().into_owned();
            if !out.ends_with('/') {
                out.push('/');
            }
            args.push(format!("+O{out}"));
            one(Invocation {
                program: setup.pipov.clone(),
                args,
                cwd: setup.cwd.clone(),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> Setup {
        Setup {
            povray: "/usr/bin/povray".into(),
            pipov: "/opt/pipov".into(),
            against: Some("/old/pipov".into()),
            cwd: "/scenes/orbit".into(),
            povray_args: vec!["orbit.ini".into(), "+W64".into()],
            frames: vec![1, 2, 3],
        }
    }

    #[test]
    fn names_round_trip_and_unknown_ones_are_named() {
        for c in Contender::all() {
            assert_eq!(Contender::parse(&c.to_string()), Ok(c));
        }
        let e = Contender::parse("incremental:fast").unwrap_err();
        assert!(e.contains("'incremental:fast'"), "{e}");
        assert!(
            e.contains("stock-wt1") && e.contains("incremental:exact"),
            "{e}"
        );
        assert_eq!(
            Contender::parse_list("complete, stock,complete").unwrap(),
            [Contender::Complete, Contender::Stock]
        );
        assert!(Contender::parse_list(",").is_err());
        assert_eq!(
            Contender::Incremental(Marks::Exact).slug(),
            "incremental-exact"
        );
    }

    #[test]
    fn exact_contenders() {
        let exact: Vec<String> = Contender::all()
            .iter()
            .filter(|c| c.meant_exact())
            .map(Contender::to_string)
            .collect();
        assert_eq!(exact, ["complete", "auto", "incremental:exact"]);
    }

    #[test]
    fn the_default_strategy_takes_no_argument() {
        assert!(strategy_args(Marks::Exact).is_empty());
        assert_eq!(strategy_args(Marks::Centre), ["--marks", "centre"]);
    }

    #[test]
    fn stock_and_the_peer_are_povray_with_its_overrides() {
        let s = setup();
        let out = Path::new("/b/stock");
        let l = launch(&Contender::Stock, &s, out, Path::new("/b/r.json"));
        assert_eq!(l.at_once, 1);
        assert_eq!(l.invocations[0].program, PathBuf::from("/usr/bin/povray"));
        assert_eq!(
            l.invocations[0].args,
            [
                "orbit.ini",
                "+W64",
                "-D",
                "-P",
                "-C",
                "Output_to_File=on",
                "+O/b/stock/"
            ]
        );
        let l = launch(&Contender::StockWt1, &s, out, Path::new("/b/r.json"));
        assert_eq!(l.invocations[0].args.last().unwrap(), "+WT1");
        let l = launch(&Contender::Xargs, &s, out, Path::new("/b/r.json"));
        assert_eq!(l.at_once, 4);
        assert_eq!(l.invocations.len(), 3);
        assert_eq!(l.frames, [Some(1), Some(2), Some(3)]);
        assert!(
            l.invocations[1]
                .args
                .ends_with(&["+WT1".into(), "+SF2".into(), "+EF2".into()])
        );
    }

    #[test]
    fn pipov_contenders_run_this_binary_with_a_report() {
        let s = setup();
        let l = launch(
            &Contender::Incremental(Marks::Exact),
            &s,
            Path::new("/b/inc"),
            Path::new("/b/reports/inc.json"),
        );
        let inv = &l.invocations[0];
        assert_eq!(inv.program, PathBuf::from("/opt/pipov"));
        assert_eq!(inv.cwd, PathBuf::from("/scenes/orbit"));
        assert_eq!(
            inv.args,
            [
                "render",
                "--mode",
                "incremental",
                "--quiet",
                "--povray",
                "/usr/bin/povray",
                "--report",
                "/b/reports/inc.json",
                "--",
                "orbit.ini",
                "+W64",
                "+O/b/inc/"
            ]
        );
        let l = launch(
            &Contender::Auto,
            &s,
            Path::new("/b/a"),
            Path::new("/b/a.json"),
        );
        assert_eq!(l.invocations[0].args[1], "--quiet");
    }

    #[test]
    fn with_against_each_pipov_contender_has_a_twin_right_after_it() {
        let listed = [
            Contender::Stock,
            Contender::Complete,
            Contender::Xargs,
            Contender::Incremental(Marks::Exact),
        ];
        let names = |cs: &[Contender]| cs.iter().map(Contender::to_string).collect::<Vec<_>>();
        assert_eq!(with_twins(&listed, false), listed);
        let all = with_twins(&listed, true);
        assert_eq!(
            names(&all),
            [
                "stock",
                "complete",
                "complete@against",
                "xargs",
                "incremental:exact",
                "incremental:exact@against"
            ]
        );
        assert_eq!(with_twins(&all, true), all, "each once");
        assert_eq!(all[5].slug(), "incremental-exact-against");
        assert!(all[2].is_pipov() && all[2].meant_exact());
        assert_eq!(all[2].twin(), None);
        assert_eq!(Contender::Stock.twin(), None);
        assert!(
            Contender::parse("complete@against").is_err(),
            "not a contender to name"
        );
        // Odd rounds run this binary first, even rounds the other; stock keeps its place.
        assert_eq!(round_order(&all, 1), [0, 1, 2, 3, 4, 5]);
        assert_eq!(round_order(&all, 2), [0, 2, 1, 3, 5, 4]);
        assert_eq!(round_order(&all, 3), round_order(&all, 1));
        assert_eq!(round_order(&listed, 2), [0, 1, 2, 3]);
    }

    #[test]
    fn a_twin_runs_the_other_binary_with_the_same_command_line() {
        let s = setup();
        let c = Contender::Incremental(Marks::Centre);
        let ours = launch(&c, &s, Path::new("/b/i"), Path::new("/b/i.json"));
        let theirs = launch(
            &c.twin().unwrap(),
            &s,
            Path::new("/b/i"),
            Path::new("/b/i.json"),
        );
        assert_eq!(theirs.invocations[0].program, PathBuf::from("/old/pipov"));
        assert_eq!(theirs.invocations[0].args, ours.invocations[0].args);
        assert_eq!(theirs.invocations[0].cwd, ours.invocations[0].cwd);
        assert_eq!((theirs.at_once, theirs.frames), (ours.at_once, ours.frames));
    }
}
