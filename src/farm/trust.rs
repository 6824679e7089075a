//! A plan is data from another machine: whoever can write the task directory can edit it, and
//! recompute any digest stored beside it. So `pipov task`, `plan --next` and `assemble` take
//! nothing from it on trust: the task directory and the working directory must be where the
//! plan says, the plan's POV-Ray arguments may set only the options on [`ALLOWED`] (what pipov
//! itself renders with: no shell-outs, no stream or INI files written, no radiosity files),
//! every file they name must lie in the working directory, the task directory or POV-Ray's own
//! include directory, the scene's inputs must have the digests the plan recorded, and the tasks
//! are derived again from the job ([`super::farm_executor`]), never read from the plan.

use std::path::{Component, Path, PathBuf};

use super::PlanFile;
use crate::options::{self, Options};
use crate::render::job::Job;

/// The options a farm plan may set (POV-Ray's attribute names, as its INI keys).
pub const ALLOWED: &[&str] = &[
    "All_Console",
    "Antialias",
    "Antialias_Depth",
    "Antialias_Gamma",
    "Antialias_Threshold",
    "Bits_Per_Color",
    "Bounding",
    "Bounding_Method",
    "Bounding_Threshold",
    "BSP_BaseAccessCost",
    "BSP_ChildAccessCost",
    "BSP_ISectCost",
    "BSP_MaxDepth",
    "BSP_MissChance",
    "Clock",
    "Compression",
    "Cyclic_Animation",
    "Debug_Console",
    "Declare",
    "Display",
    "Display_Gamma",
    "Dither",
    "Dither_Method",
    "Draw_Vistas",
    "End_Column",
    "End_Row",
    "Fatal_Console",
    "Field_Render",
    "File_Gamma",
    "Final_Clock",
    "Final_Frame",
    "Frame_Step",
    "Grayscale_Output",
    "Height",
    "High_Reproducibility",
    "Include_Header",
    "Initial_Clock",
    "Initial_Frame",
    "Input_File_Name",
    "Jitter",
    "Jitter_Amount",
    "Library_Path",
    "Light_Buffer",
    "Max_Image_Buffer_Memory",
    "Odd_Field",
    "Output_Alpha",
    "Output_File_Name",
    "Output_File_Type",
    "Output_To_File",
    "Pause_When_Done",
    "Preview_End_Size",
    "Preview_Start_Size",
    "Quality",
    "Remove_Bounds",
    "Render_Block_Size",
    "Render_Block_Step",
    "Render_Console",
    "Render_Pattern",
    "Sampling_Method",
    "Split_Unions",
    "Start_Column",
    "Start_Row",
    "Statistic_Console",
    "Subset_End_Frame",
    "Subset_Start_Frame",
    "Test_Abort",
    "Test_Abort_Count",
    "Verbose",
    "Version",
    "Vista_Buffer",
    "Warning_Console",
    "Warning_Level",
    "Width",
    "Work_Threads",
];

/// POV-Ray's own include files (Debian's `povray-includes`), which any scene may read.
const POVRAY_SHARE: &str = "/usr/share/povray-3.7";

/// The plan's place and arguments: where it must be read from and run, and what its
/// arguments may set. `dir` and `cwd` are this run's (canonical).
pub(super) fn check_plan(plan: &PlanFile, dir: &Path, cwd: &Path) -> Result<(), String> {
    let field =
        |f: &str, why: String| Err(format!("{}: {f}: {why}", PlanFile::path(dir).display()));
    if !same_dir(&plan.dir, dir) {
        return field(
            "dir",
            format!("the plan is for {}, not this directory", plan.dir.display()),
        );
    }
    if !same_dir(&plan.cwd, cwd) {
        return field(
            "cwd",
            format!(
                "the plan was made in {}; run its tasks there (this is {})",
                plan.cwd.display(),
                cwd.display()
            ),
        );
    }
    if plan.count == 0 || plan.attempts == 0 {
        return field("count", "must be at least 1".into());
    }
    if plan.nonce.is_empty() || !plan.nonce.chars().all(|c| c.is_ascii_hexdigit()) {
        return field("nonce", "must be hex digits".into());
    }
    if !plan.pipov.is_absolute() {
        return field("pipov", "must be an absolute path".into());
    }
    // Files the arguments name are read as INI files or the scene: only where the plan may
    // read (checked before the options are parsed, which reads them).
    for a in &plan.args {
        // `KEY=VALUE` words, however the argument is split, named before anything is read.
        for word in a.split_whitespace() {
            if let Some((key, _)) = word.split_once('=')
                && !key.starts_with(['+', '-'])
                && options::is_ini_key(key)
                && !ALLOWED.iter().any(|k| k.eq_ignore_ascii_case(key))
            {
                return field(
                    "args",
                    format!("{a}: {key} is not an option a farm plan may set"),
                );
            }
        }
        let a_file = !(a.starts_with('+') || a.starts_with('-') || a.contains('='));
        if a_file && !inside(&cwd.join(a), &[cwd, dir]) {
            return field(
                "args",
                format!("{a} is outside {} and {}", cwd.display(), dir.display()),
            );
        }
    }
    let set = options::attributes_set_by(&plan.args, cwd)
        .map_err(|e| format!("{}: args: {e}", PlanFile::path(dir).display()))?;
    for (attr, how) in &set {
        if !ALLOWED.iter().any(|a| a.eq_ignore_ascii_case(attr)) {
            return field(
                "args",
                format!("{how}: {attr} is not an option a farm plan may set"),
            );
        }
        if attr == "Library_Path" && !inside(&cwd.join(how), &[cwd, dir, Path::new(POVRAY_SHARE)]) {
            return field(
                "args",
                format!(
                    "Library_Path {how} is outside {} and {}",
                    cwd.display(),
                    dir.display()
                ),
            );
        }
    }
    Ok(())
}

/// The pipov binary task command lines name: `given` (`--pipov`) or this one, absolute (from
/// `cwd`), never a value from a plan. Refused if it is not UTF-8 or has control characters,
/// which no quoting carries safely through a farm manager's line-based lists.
pub(super) fn pipov_command(given: Option<&Path>, cwd: &Path) -> Result<PathBuf, String> {
    let pipov = match given {
        Some(p) => p.to_path_buf(),
        None => std::env::current_exe().map_err(|e| format!("the pipov binary: {e}"))?,
    };
    let pipov = cwd.join(pipov);
    match pipov.to_str() {
        None => Err(format!(
            "--pipov {}: not UTF-8, which a task list cannot hold",
            pipov.display()
        )),
        Some(s) if s.chars().any(char::is_control) => Err(format!(
            "--pipov {s:?}: has control characters, which a task list cannot hold"
        )),
        Some(_) => Ok(pipov),
    }
}

/// The job's files: the scene, the INI files and the frames' directory lie in the working
/// directory or the task directory.
pub(super) fn check_job(job: &Job, dir: &Path, cwd: &Path) -> Result<(), String> {
    let o: &Options = &job.options;
    let roots = [cwd, dir];
    let refuse = |f: &str, p: &Path| {
        Err(format!(
            "{}: args: {f} {} is outside {} and {}",
            PlanFile::path(dir).display(),
            p.display(),
            cwd.display(),
            dir.display()
        ))
    };
    let input = cwd.join(&o.input_file);
    if !inside(&input, &roots) {
        return refuse("Input_File_Name", &input);
    }
    for ini in &o.ini_files {
        let ini = cwd.join(ini);
        // povray.ini is this machine's own.
        if Some(ini.as_path()) != job.env.povini.as_deref()
            && !ini.starts_with(&job.env.system_ini)
            && !inside(&ini, &roots)
            && !is_povray_ini(&ini, job)
        {
            return refuse("INI file", &ini);
        }
    }
    for frame in job.frame_keys() {
        if let Some(path) = job.final_path(frame)
            && !inside(&path, &roots)
        {
            return refuse("Output_File_Name", &path);
        }
    }
    Ok(())
}

/// Whether `ini` is one of the povray.ini files POV-Ray itself reads on this machine.
fn is_povray_ini(ini: &Path, job: &Job) -> bool {
    let env = &job.env;
    let mut own: Vec<PathBuf> = vec![env.cwd.join("povray.ini"), env.system_ini.clone()];
    if let Some(h) = &env.home {
        own.push(h.join(".povray/3.7/povray.ini"));
        own.push(h.join(".povrayrc"));
    }
    own.iter().any(|o| o == ini)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    canonical(a) == canonical(b)
}

/// `p` made absolute and without `.` and `..` (resolved through links where it exists).
fn canonical(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    // A file not there yet (a frame): its directory resolved, the name kept.
    if let (Some(parent), Some(name)) = (p.parent(), p.file_name())
        && let Ok(c) = parent.canonicalize()
    {
        return c.join(name);
    }
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

/// Whether `p` lies in one of `roots`.
fn inside(p: &Path, roots: &[&Path]) -> bool {
    let p = canonical(p);
    roots.iter().any(|r| p.starts_with(canonical(r)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_inside_only_after_dot_dots_and_links_are_resolved() {
        let d = tempfile::tempdir().unwrap();
        let root = d.path().join("scene");
        std::fs::create_dir(&root).unwrap();
        assert!(inside(&root.join("a.pov"), &[&root]));
        assert!(!inside(&root.join("../b.pov"), &[&root]));
        std::os::unix::fs::symlink("/etc", root.join("etc")).unwrap();
        assert!(!inside(&root.join("etc/passwd"), &[&root]));
    }

    #[test]
    fn a_pipov_with_control_characters_is_refused() {
        let cwd = Path::new("/work");
        assert_eq!(
            pipov_command(Some(Path::new("bin/pipov")), cwd).unwrap(),
            Path::new("/work/bin/pipov")
        );
        assert!(pipov_command(None, cwd).unwrap().is_absolute());
        for bad in ["/tmp/x\nevil.sh", "/tmp/x\revil", "/tmp/\u{1b}[2J"] {
            let why = pipov_command(Some(Path::new(bad)), cwd).unwrap_err();
            assert!(why.contains("control characters"), "{why}");
        }
    }

    #[test]
    fn shell_outs_and_stream_files_are_not_on_the_allowlist() {
        for a in [
            "Pre_Frame_Command",
            "Post_Scene_Command",
            "All_File",
            "Statistic_File",
            "Render_File",
            "Fatal_File",
            "Create_Ini",
            "Radiosity_File_Name",
        ] {
            assert!(!ALLOWED.contains(&a), "{a}");
        }
    }
}
