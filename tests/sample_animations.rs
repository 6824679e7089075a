//! POV-Ray's own sample animations (Debian's povray-examples), rendered small in complete mode,
//! against stock POV-Ray: 0 differing pixels in every frame.

mod common;

use common::*;

const SAMPLES: &str = "/usr/share/povray-3.7/scenes/animations";

fn check(name: &str, ini: &str, extra: &[&str], single_thread_reference: bool) {
    let dir = copy_scene(&format!("{SAMPLES}/{name}"));
    let d = dir.path();
    let mut args = vec![ini, "+W64", "+H48"];
    args.extend_from_slice(extra);
    let s = stock(d, &args, &d.join("stock"), single_thread_reference);
    assert!(s.status.success(), "{name}: stock failed: {}", stderr(&s));
    let out = d.join("ours");
    std::fs::create_dir_all(&out).unwrap();
    let o = format!("+O{}/", out.display());
    let mut ours = args.clone();
    ours.extend(["--mode", "complete", "--quiet", o.as_str()]);
    let r = pipov(d, &ours);
    assert!(r.status.success(), "{name}: {}", stderr(&r));
    assert_same_frames(&out, &d.join("stock"));
}

#[test]
fn float_and_vector_animations() {
    for n in ["float1", "float2", "float3", "float4"] {
        check(n, &format!("{n}.ini"), &[], false);
    }
    for n in ["vect1", "vect2"] {
        check(n, &format!("{n}.ini"), &[], false);
    }
}

#[test]
fn texture_and_lighting_animations() {
    for n in ["ambient", "clockd", "diffuse", "speclr"] {
        check(n, &format!("{n}.ini"), &[], false);
    }
    check("quilted", "plotqlt.ini", &[], false);
    // reflection.ini names reflect.pov, which Debian ships as reflection.pov.
    check("reflection", "reflection.ini", &["+Ireflection.pov"], false);
}

#[test]
fn camera_spline_and_other_animations() {
    for n in ["camera2", "splinefollow", "fractalzoom", "l_o"] {
        check(n, &format!("{n}.ini"), &[], false);
    }
    // Radiosity: stock is repeatable only single-threaded, so that is the reference.
    check("raddem", "raddem.ini", &[], true);
}
