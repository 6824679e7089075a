// The trivial scene of tests/options_vs_povray.rs: no objects, one #debug line per frame with
// what the animation loop declared, so the test can compare frame numbers and clocks.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#debug concat("PIPOV frame=", str(frame_number, 0, 0), " clock=", str(clock, 0, 9), "\n")
