//! Output file names as POV-Ray 3.7.0.10 builds them (`ImageProcessing::GetOutputFilename`),
//! with the rules measured on the Debian binary:
//! - no (or an empty) `Output_File_Name`: the input file's directory and name, its last
//!   `.suffix` replaced by the type's extension (`sub/s.pov` -> `sub/s.png`);
//! - a name ending in `/`, or a name that is just the extension (`.png`, `out/.png`): that
//!   directory (the working directory for `.png`) and the input file's name;
//! - any other name: kept (relative to the working directory, not the input's), a trailing `.`
//!   or the type's own extension (case-sensitive) removed, then the extension added
//!   (`foo.png` -> `foo.png`, `foo.PNG` -> `foo.PNG.png`, `foo.tga` -> `foo.tga.png`);
//! - animations: the frame number written over `digits` zeros appended to the name, where
//!   `digits` is the width of the final frame number; a longer frame number overwrites the end
//!   of the name (`abc`, 1 digit, frame 12 -> `ab12.png`), and frame numbers <= 0 leave zeros.
//! - repeated `/` collapse to one.

/// The file name part (after the last `/`).
fn split(path: &str) -> (&str, &str) {
    match path.rfind('/') {
        Some(i) => (&path[..=i], &path[i + 1..]),
        None => ("", path),
    }
}

fn collapse_slashes(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c == '/' && out.ends_with('/') {
            continue;
        }
        out.push(c);
    }
    out
}

/// The input name without its last `.suffix`.
fn input_stem(input: &str) -> String {
    let (_, file) = split(input);
    match file.rfind('.') {
        Some(i) => file[..i].to_string(),
        None => file.to_string(),
    }
}

/// The output file name for `input`, `Output_File_Name` (`name`), extension `ext` (with its
/// dot) and, for animations, `(frame, digits)`.
pub(crate) fn output_file_name(
    name: Option<&str>,
    input: &str,
    ext: &str,
    frame: Option<(i64, usize)>,
) -> String {
    let name = name.filter(|n| !n.is_empty());
    let (dir, mut stem) = match name {
        None => (split(input).0.to_string(), input_stem(input)),
        Some(n) => {
            let (dir, file) = split(n);
            if file.is_empty() || file == ext {
                (dir.to_string(), input_stem(input))
            } else {
                let mut stem = file.to_string();
                if let Some(i) = stem.rfind('.')
                    && (i == stem.len() - 1 || &stem[i..] == ext)
                {
                    stem.truncate(i);
                }
                (dir.to_string(), stem)
            }
        }
    };
    if let Some((frame, digits)) = frame
        && digits > 0
    {
        let mut chars: Vec<char> = stem.chars().collect();
        chars.extend(std::iter::repeat_n('0', digits));
        let mut n = frame;
        let mut i = chars.len();
        while n > 0 && i > 0 {
            i -= 1;
            chars[i] = char::from(b'0' + (n % 10) as u8);
            n /= 10;
        }
        stem = chars.into_iter().collect();
    }
    collapse_slashes(&format!("{dir}{stem}{ext}"))
}

/// The render state file POV-Ray keeps beside an output file while it renders it (`orbit1.png`
/// -> `orbit1.pov-state`, measured with strace): it writes it for every frame, reads it to
/// resume with `+C`, and deletes it when the frame is done.
pub fn render_state_path(output: &std::path::Path) -> std::path::PathBuf {
    output.with_extension("pov-state")
}

#[cfg(test)]
mod tests {
    use super::output_file_name as name;

    #[test]
    fn the_render_state_file_is_beside_the_frame() {
        use std::path::Path;
        let state = |p: &str| super::render_state_path(Path::new(p));
        assert_eq!(state("out/orbit1.png"), Path::new("out/orbit1.pov-state"));
        assert_eq!(state("foo.bar.tga"), Path::new("foo.bar.pov-state"));
    }

    #[test]
    fn default_name_goes_next_to_the_input() {
        assert_eq!(name(None, "sub/s.pov", ".png", None), "sub/s.png");
        assert_eq!(name(Some(""), "sub/d.v1.pov", ".png", None), "sub/d.v1.png");
        assert_eq!(name(None, "/a/b/s", ".tga", None), "/a/b/s.tga");
        assert_eq!(name(None, "s/../d.pov", ".png", None), "s/../d.png");
    }

    #[test]
    fn given_names_and_directories() {
        assert_eq!(name(Some("foo"), "sub/d.pov", ".png", None), "foo.png");
        assert_eq!(name(Some("foo.png"), "sub/d.pov", ".png", None), "foo.png");
        assert_eq!(
            name(Some("foo.PNG"), "sub/d.pov", ".png", None),
            "foo.PNG.png"
        );
        assert_eq!(
            name(Some("foo.tga"), "sub/d.pov", ".png", None),
            "foo.tga.png"
        );
        assert_eq!(name(Some("foo."), "sub/d.pov", ".png", None), "foo.png");
        assert_eq!(name(Some("out/"), "sub/d.pov", ".png", None), "out/d.png");
        assert_eq!(name(Some(".png"), "sub/d.pov", ".png", None), "d.png");
        assert_eq!(
            name(Some("out/.png"), "sub/d.pov", ".png", None),
            "out/d.png"
        );
        assert_eq!(name(Some("out//x"), "sub/d.pov", ".png", None), "out/x.png");
        assert_eq!(name(Some("./z"), "sub/d.pov", ".png", None), "./z.png");
        assert_eq!(name(Some("x.jpeg"), "d.pov", ".jpg", None), "x.jpeg.jpg");
    }

    #[test]
    fn frame_numbers_are_padded_to_the_final_frame_width() {
        assert_eq!(name(None, "d.pov", ".png", Some((4, 2))), "d04.png");
        assert_eq!(name(None, "d.pov", ".png", Some((98, 3))), "d098.png");
        assert_eq!(
            name(Some("out/q.png"), "d.pov", ".png", Some((3, 2))),
            "out/q03.png"
        );
        assert_eq!(
            name(Some("ab.c.png"), "d.pov", ".png", Some((3, 2))),
            "ab.c03.png"
        );
        assert_eq!(
            name(Some("abc"), "d.pov", ".png", Some((12, 1))),
            "ab12.png"
        );
        assert_eq!(name(None, "sub/d.pov", ".png", Some((12, 1))), "sub/12.png");
        assert_eq!(name(None, "d.pov", ".png", Some((0, 1))), "d0.png");
    }
}
