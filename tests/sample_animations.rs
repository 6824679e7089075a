//! POV-Ray's own sample animations (Debian's povray-examples), rendered small in complete mode,
//! against stock POV-Ray: 0 differing pixels in every frame. One test per sample.

mod common;

use common::*;

/// `animations/DIR` with `ini`, at 64x48, in complete mode.
fn sample(dir: &str, ini: &str) -> Case {
    Case::sample(&format!("animations/{dir}"))
        .ini(ini)
        .args(&["+W64", "+H48"])
        .mode(Mode::Complete)
}

cases! {
    // Float and vector animations.
    float1: sample("float1", "float1.ini");
    float2: sample("float2", "float2.ini");
    float3: sample("float3", "float3.ini");
    float4: sample("float4", "float4.ini");
    vect1: sample("vect1", "vect1.ini");
    vect2: sample("vect2", "vect2.ini");
    // Texture and lighting animations.
    ambient: sample("ambient", "ambient.ini");
    clockd: sample("clockd", "clockd.ini");
    diffuse: sample("diffuse", "diffuse.ini");
    speclr: sample("speclr", "speclr.ini");
    quilted: sample("quilted", "plotqlt.ini");
    /// reflection.ini names reflect.pov, which Debian ships as reflection.pov.
    reflection: sample("reflection", "reflection.ini").args(&["+Ireflection.pov"]);
    // Camera, spline and other animations.
    camera2: sample("camera2", "camera2.ini");
    splinefollow: sample("splinefollow", "splinefollow.ini");
    fractalzoom: sample("fractalzoom", "fractalzoom.ini");
    l_o: sample("l_o", "l_o.ini");
    /// Radiosity: stock is repeatable only single-threaded, so that is the reference.
    raddem: sample("raddem", "raddem.ini").stock_one_thread();
}
