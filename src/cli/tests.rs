use super::*;

fn cmd(args: &[&str]) -> Result<Command, clap::Error> {
    parse(args.iter().map(OsString::from).collect())
}

#[test]
fn povray_switches_stay_povray_s() {
    let Ok(Command::Render(r)) = cmd(&[
        "pipov",
        "render",
        "scene.pov",
        "-j",
        "+W640",
        "--jobs",
        "6",
        "+A0.3",
        "--mode=complete",
        "Width=3",
    ]) else {
        panic!("render parses");
    };
    assert_eq!(r.jobs, Some(6));
    assert!(matches!(r.mode, ModeArg::Complete));
    assert_eq!(
        r.povray_args,
        ["scene.pov", "-j", "+W640", "+A0.3", "Width=3"]
    );
}

#[test]
fn render_is_the_default_subcommand() {
    let Ok(Command::Render(r)) = cmd(&["pipov", "scene.ini", "+KFF5", "--quiet"]) else {
        panic!("render parses");
    };
    assert!(r.quiet);
    assert_eq!(r.povray_args, ["scene.ini", "+KFF5"]);
}

#[test]
fn unknown_long_option_is_rejected_by_name() {
    let e = cmd(&["pipov", "render", "scene.ini", "--jbos", "4"]).unwrap_err();
    assert!(e.to_string().contains("--jbos"), "{e}");
}

#[test]
fn counts_are_whole_numbers_of_at_least_one() {
    assert_eq!(at_least_one::<usize>("6"), Ok(6));
    assert!(at_least_one::<usize>("0").is_err());
    assert!(at_least_one::<u32>("-1").unwrap_err().contains("negative"));
    assert!(at_least_one::<u32>("1.5").is_err());
    assert!(
        at_least_one::<u32>("99999999999")
            .unwrap_err()
            .contains("too large")
    );
    assert_eq!(positive_seconds("0.5"), Ok(0.5));
    assert!(positive_seconds("0").is_err());
    assert!(positive_seconds("inf").is_err());
    // A negative value reaches the validator, not clap's "use '-- -1'" hint.
    let e = cmd(&["pipov", "render", "s.ini", "--jobs", "-1"]).unwrap_err();
    assert!(e.to_string().contains("-1 is negative"), "{e}");
    let e = cmd(&["pipov", "render", "s.ini", "--attempts", "0"]).unwrap_err();
    assert!(e.to_string().contains("at least 1"), "{e}");
}

#[test]
fn one_name_cannot_be_static_and_dynamic() {
    let Ok(Command::Render(r)) = cmd(&[
        "pipov",
        "render",
        "s.ini",
        "--static",
        "clock",
        "--dynamic",
        "clock",
    ]) else {
        panic!("render parses");
    };
    let e = r.config(&Backend::local()).unwrap_err();
    assert!(e.to_string().contains("'clock'"), "{e}");
}

#[test]
fn an_unknown_subcommand_is_not_an_ini_file() {
    let e = cmd(&["pipov", "rendr", "s.ini"]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidSubcommand);
    assert!(e.to_string().contains("did you mean 'render'"), "{e}");
    for povray_arg in [
        "+W320",
        "-D",
        "Width=3",
        "scene.POV",
        "x.ini",
        "x.ini[Low]",
        "Cargo.toml",
    ] {
        assert!(is_povray_arg(povray_arg), "{povray_arg}");
    }
    assert!(!is_povray_arg("rendr"));
    assert_eq!(edit_distance("rendr", "render"), 1);
    assert_eq!(edit_distance("", "help"), 4);
}

#[test]
fn bound_is_a_subcommand_with_its_step() {
    let Ok(Command::Bound(b)) = cmd(&["pipov", "bound", "a.ini", "+KFF4", "--step", "2"]) else {
        panic!("bound parses");
    };
    assert_eq!(b.step, 2);
    assert_eq!(b.povray_args, ["a.ini", "+KFF4"]);
    let Ok(Command::Bound(b)) = cmd(&["pipov", "bound", "a.ini"]) else {
        panic!("bound parses");
    };
    assert_eq!(b.step, 5);
    assert!(cmd(&["pipov", "bound", "a.ini", "--step", "0"]).is_err());
}

#[test]
fn bench_is_a_subcommand_with_its_contenders() {
    let Ok(Command::Bench(b)) = cmd(&[
        "pipov",
        "bench",
        "a.ini",
        "+W64",
        "--out",
        "b",
        "--contenders",
        "stock-wt1,incremental:exact",
        "--rounds",
        "1",
    ]) else {
        panic!("bench parses");
    };
    assert_eq!(b.povray_args, ["a.ini", "+W64"]);
    assert_eq!(b.out, PathBuf::from("b"));
    assert_eq!(b.rounds, Some(1));
    assert_eq!(
        b.contenders.unwrap().0,
        [Contender::StockWt1, Contender::Incremental(Marks::Exact)]
    );
    let e = cmd(&[
        "pipov",
        "bench",
        "a.ini",
        "--out",
        "b",
        "--contenders",
        "fast",
    ])
    .unwrap_err();
    assert!(e.to_string().contains("unknown contender 'fast'"), "{e}");
    assert!(
        cmd(&["pipov", "bench", "a.ini"]).is_err(),
        "--out is needed"
    );
    let Ok(Command::Bench(b)) = cmd(&["pipov", "bench", "a.ini", "--out", "b", "--against", "old"])
    else {
        panic!("--against parses");
    };
    assert_eq!(b.against, Some(PathBuf::from("old")));
    let e = cmd(&[
        "pipov",
        "bench",
        "--matrix",
        "a.ini",
        "--out",
        "b",
        "--against",
        "old",
    ])
    .unwrap_err();
    assert!(e.to_string().contains("--matrix"), "{e}");
}

#[test]
fn verify_options() {
    let Ok(Command::Verify(v)) = cmd(&[
        "pipov",
        "verify",
        "a.ini",
        "--tolerance",
        "2",
        "--json",
        "--stock-dir",
        "s",
        "-A",
    ]) else {
        panic!("verify parses");
    };
    assert_eq!(v.tolerance, 2);
    assert!(v.json);
    assert_eq!(v.stock_dir, Some(PathBuf::from("s")));
    assert_eq!(v.render.povray_args, ["a.ini", "-A"]);
}
