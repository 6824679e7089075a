use super::*;

fn ini(text: &str, section: Option<&str>) -> Store {
    let dir = std::env::temp_dir();
    let mut p = Parser::new(&dir);
    p.parse_ini_bytes(text.as_bytes().to_vec(), section, "test.ini")
        .unwrap();
    p.store
}

#[test]
fn scans_numbers_like_sscanf() {
    assert_eq!(scan_int("  42x"), Some(42));
    assert_eq!(scan_int("1.5"), Some(1));
    assert_eq!(scan_int("-7"), Some(-7));
    assert_eq!(scan_int("x1"), None);
    assert_eq!(scan_float(".5"), Some(0.5));
    assert_eq!(scan_float("0.3x"), Some(0.3));
    assert_eq!(scan_float("1e2"), Some(100.0));
    assert_eq!(scan_float("1e"), Some(1.0));
    assert_eq!(scan_float("e1"), None);
}

#[test]
fn booleans_are_prefix_matches() {
    for t in ["on", "On", "TRUE", "yes", "1", "t", "y", "o", "", "10"] {
        assert!(is_true(t), "{t}");
    }
    for f in ["off", "Off", "false", "no", "0", "2", "x"] {
        assert!(!is_true(f), "{f}");
    }
}

#[test]
fn ini_keys_spacing_comments_and_switches() {
    let s = ini(
        "; c\n# c\nWidth = 40\nHeight=30   ; t\n+A0.25 -J +R2\nantialias_gamma=1.8\n",
        None,
    );
    assert_eq!(s.int("Width"), Some(40));
    assert_eq!(s.int("Height"), Some(30));
    assert_eq!(s.float("Antialias_Threshold"), Some(0.25));
    assert_eq!(s.bool("Antialias"), Some(true));
    assert_eq!(s.bool("Jitter"), Some(false));
    assert_eq!(s.int("Antialias_Depth"), Some(2));
    assert_eq!(s.float("Antialias_Gamma"), Some(1.8));
}

#[test]
fn sections_are_read_only_when_selected() {
    let text = "Width=1\n[Low]\nWidth=2\n[high]\nWidth=3\n";
    assert_eq!(ini(text, None).int("Width"), Some(1));
    assert_eq!(ini(text, Some("low")).int("Width"), Some(2));
    assert_eq!(ini(text, Some("HIGH")).int("Width"), Some(3));
    assert_eq!(ini(text, Some("none")).int("Width"), Some(1));
}

#[test]
fn quoted_and_spaced_strings() {
    let s = ini(
        "Output_File_Name = my out.png\nInput_File_Name='d.pov'\n",
        None,
    );
    assert_eq!(s.str("Output_File_Name"), Some("my out.png"));
    assert_eq!(s.str("Input_File_Name"), Some("d.pov"));
    let s = ini("Output_File_Name=\"a b.png\"\n", None);
    assert_eq!(s.str("Output_File_Name"), Some("a b.png"));
}

#[test]
fn library_path_lists_accumulate() {
    let s = ini("Library_Path=a, b\nLibrary_Path=\"c d\"\n+Le\n", None);
    assert_eq!(s.library_paths, vec!["a", "b", "c d", "e"]);
}

#[test]
fn slash_comments_are_not_comments() {
    let dir = std::env::temp_dir();
    let mut p = Parser::new(&dir);
    assert!(
        p.parse_ini_bytes(b"// no\n".to_vec(), None, "x.ini")
            .is_err()
    );
}

#[test]
fn switch_table_order_and_parameters() {
    let dir = std::env::temp_dir();
    let mut p = Parser::new(&dir);
    p.parse_command("+kfi2 +KFF12 +KI0.5 +KF2 +SF0.5 +EF7 +FN16 +UA -GD +WT3")
        .unwrap();
    let s = &p.store;
    assert_eq!(s.int("Initial_Frame"), Some(2));
    assert_eq!(s.int("Final_Frame"), Some(12));
    assert_eq!(s.float("Initial_Clock"), Some(0.5));
    assert_eq!(s.float("Final_Clock"), Some(2.0));
    assert_eq!(s.float("Subset_Start_Frame"), Some(0.5));
    assert_eq!(s.int("Subset_End_Frame"), Some(7));
    assert_eq!(s.str("Output_File_Type"), Some("N"));
    assert_eq!(s.int("Bits_Per_Color"), Some(16));
    assert_eq!(s.bool("Output_Alpha"), Some(true));
    assert_eq!(s.bool("Debug_Console"), Some(false));
    assert_eq!(s.int("Work_Threads"), Some(3));
    for refused_by_povray in [
        "+A1", "+A.3", "+SF.5", "+K", "+W", "+Z", "+FS", "+FBg", "+FNx",
    ] {
        let mut p = Parser::new(&dir);
        assert!(
            p.parse_command(refused_by_povray).is_err(),
            "{refused_by_povray}"
        );
    }
}

#[test]
fn minus_switch_with_value_turns_off_and_sets() {
    let dir = std::env::temp_dir();
    let mut p = Parser::new(&dir);
    p.parse_command("+A -A0.4").unwrap();
    assert_eq!(p.store.bool("Antialias"), Some(false));
    assert_eq!(p.store.float("Antialias_Threshold"), Some(0.4));
}

#[test]
fn plain_words_are_scene_library_or_ini() {
    let dir = std::env::temp_dir();
    let mut p = Parser::new(&dir);
    p.parse_command("scenes/a.POV inc/").unwrap();
    assert_eq!(p.store.str("Input_File_Name"), Some("scenes/a.POV"));
    assert_eq!(p.store.library_paths, vec!["inc/"]);
    assert!(p.parse_command("surely-missing-pipov.ini").is_err());
    assert!(p.parse_command("Nonsense=3").is_err());
}
