use super::*;

fn rank(rank: i32, povray: Result<&str, &str>) -> Rank {
    Rank {
        rank,
        hello: Hello {
            host: format!("host{rank}"),
            cores: 2,
            jobs: None,
            povray: povray.map(String::from).map_err(String::from),
            povray_ini: Some(("/etc/povray/3.7/povray.ini".into(), Ok("ab12".into()))),
        },
    }
}

#[test]
fn every_rank_must_run_the_managers_povray() {
    let v37 = "POV-Ray 3.7.0.10.unofficial";
    let same = [rank(1, Ok(v37)), rank(2, Ok(v37))];
    assert_eq!(check_versions(&Ok(v37.into()), &same), Ok(()));
    let other = [rank(1, Ok(v37)), rank(2, Ok("POV-Ray 3.8.0"))];
    let e = check_versions(&Ok(v37.into()), &other).unwrap_err();
    assert!(e.contains("rank 2 on host2") && e.contains("3.8.0"), "{e}");
    // No POV-Ray on the manager's host: the workers must agree with rank 1's.
    let e = check_versions(&Err("not found".into()), &other).unwrap_err();
    assert!(e.contains("rank 2") && e.contains("rank 1"), "{e}");
    assert_eq!(check_versions(&Err("not found".into()), &same), Ok(()));
    // A worker without POV-Ray.
    let none = [rank(1, Ok(v37)), rank(2, Err("povray: not found"))];
    let e = check_versions(&Ok(v37.into()), &none).unwrap_err();
    assert!(e.contains("rank 2 on host2: no POV-Ray"), "{e}");
}

#[test]
fn every_rank_must_read_the_managers_files() {
    let ranks = [rank(1, Ok("v")), rank(2, Ok("v"))];
    let files: Vec<PathBuf> = vec!["/s/scene.pov".into(), "/inc/colors.inc".into()];
    let mine: Vec<FileDigest> = vec![Ok("aaaa".into()), Ok("bbbb".into())];
    let same = |r| (r, mine.clone());
    let both = [same(&ranks[0]), same(&ranks[1])];
    assert_eq!(check_files(&files, &mine, &both), Ok(()));
    let other = [
        same(&ranks[0]),
        (&ranks[1], vec![Ok("aaaa".into()), Ok("cccc".into())]),
    ];
    let e = check_files(&files, &mine, &other).unwrap_err();
    assert!(
        e.contains("rank 2 on host2 reads another /inc/colors.inc"),
        "{e}"
    );
    assert!(e.contains("cccc") && e.contains("bbbb"), "{e}");
    let unreadable = [(
        &ranks[0],
        vec![Err("No such file".into()), Ok("bbbb".into())],
    )];
    let e = check_files(&files, &mine, &unreadable).unwrap_err();
    assert!(
        e.contains("rank 1 on host1 cannot read /s/scene.pov: No such file"),
        "{e}"
    );
    // What the manager cannot read itself is the run's to report.
    let none: Vec<FileDigest> = vec![Err("gone".into()), Ok("bbbb".into())];
    assert_eq!(check_files(&files, &none, &unreadable), Ok(()));
}

#[test]
fn the_planner_is_told_every_rank_s_slots_and_every_host_s_cores() {
    let on = |r: i32, host: &str, cores, jobs| Rank {
        rank: r,
        hello: Hello {
            host: host.into(),
            cores,
            jobs,
            ..rank(r, Ok("v")).hello
        },
    };
    let exec = |ranks| {
        MpiExecutor(Arc::new(Shared {
            ranks,
            out: Mutex::new(mpsc::channel().0),
            pending: Pending::default(),
            next: AtomicU64::new(0),
        }))
    };
    // Two ranks on one 2-core host with --jobs 2 each, one on a 4-core host.
    let e = exec(vec![
        on(1, "a", 2, Some(2)),
        on(2, "a", 2, Some(2)),
        on(3, "b", 4, Some(3)),
    ]);
    let c = e.deployment().capacity(1);
    assert_eq!((c.workers, c.cores), (7, 6));
    // Without --jobs, each rank runs as many per core of its host as asked for here.
    let e = exec(vec![on(1, "a", 2, None), on(2, "b", 8, None)]);
    let here = crate::run::cores();
    let per = |cores: usize| (4 * cores).div_ceil(here).max(1);
    assert_eq!(e.deployment().capacity(4).workers, per(2) + per(8));
    assert_eq!(e.deployment().capacity(4).cores, 10);
}

#[test]
fn a_host_that_does_not_see_the_scratch_directory_gets_a_copy() {
    let d = tempfile::tempdir().unwrap();
    let theirs = d.path().join("pipov-manager");
    for dir in ["static/inc", "t3-a1"] {
        std::fs::create_dir_all(theirs.join(dir)).unwrap();
    }
    for (f, text) in [
        ("owner", "me"),
        ("children", "12"),
        ("static/scene.pov", "sphere {}"),
        ("static/inc/a.inc", "#declare A = 1;"),
        ("t3-a1/stdout.txt", "out"),
    ] {
        std::fs::write(theirs.join(f), text).unwrap();
    }
    // Only what POV-Ray may read: not the attempts' directories nor the run's marks.
    let inputs: Vec<PathBuf> = scratch_inputs(&theirs)
        .into_iter()
        .map(|(p, _)| p)
        .collect();
    assert_eq!(
        inputs,
        [PathBuf::from("static/inc/a.inc"), "static/scene.pov".into()]
    );
    let message = |root: &std::path::Path, rel: &str| {
        let content = std::fs::read(theirs.join(rel)).unwrap_or_default();
        file_message(root, std::path::Path::new(rel), &content)
    };
    // The manager's own directory, seen here: nothing is written into it.
    let mut copies = ScratchCopies::default();
    std::fs::remove_file(theirs.join("static/scene.pov")).unwrap();
    copies
        .receive(&message(&theirs, "static/scene.pov"))
        .unwrap();
    assert!(!theirs.join("static/scene.pov").exists());
    // A directory this host does not have: copied at the same path, private, removed at
    // the end.
    std::fs::write(theirs.join("static/scene.pov"), "sphere {}").unwrap();
    let elsewhere = d.path().join("other-host/pipov-manager");
    // The manager's message, addressed to a directory this host lacks.
    let m = message(&elsewhere, "static/inc/a.inc");
    copies.receive(&m).unwrap();
    let copied = elsewhere.join("static/inc/a.inc");
    assert_eq!(std::fs::read_to_string(&copied).unwrap(), "#declare A = 1;");
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(&elsewhere).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o700);
    assert!(copies.prepare(&elsewhere));
    assert!(!copies.prepare(&theirs));
    // Never outside the directory.
    let header = serde_json::to_vec(&(&elsewhere, "../escape")).unwrap();
    let bad = [&(header.len() as u32).to_le_bytes()[..], &header, b"x"].concat();
    assert!(copies.receive(&bad).is_err());
    assert!(copies.receive(b"xy").is_err());
    copies.remove();
    assert!(!elsewhere.exists() && theirs.join("owner").exists());
}

#[test]
fn every_rank_must_read_the_managers_povray_ini() {
    let ranks = [rank(1, Ok("v")), rank(2, Ok("v"))];
    let ini = |p: &str, d: &str| Some((PathBuf::from(p), Ok(d.to_string())));
    // The same bytes, wherever they are.
    assert_eq!(
        check_povray_ini(&ini("/home/u/.povray/3.7/povray.ini", "ab12"), &ranks),
        Ok(())
    );
    let e = check_povray_ini(&ini("/etc/povray/3.7/povray.ini", "ffff"), &ranks).unwrap_err();
    assert!(
        e.starts_with("rank 1 on host1: its POV-Ray reads the povray.ini"),
        "{e}"
    );
    let e = check_povray_ini(&None, &ranks).unwrap_err();
    assert!(e.contains("the manager's none"), "{e}");
}
