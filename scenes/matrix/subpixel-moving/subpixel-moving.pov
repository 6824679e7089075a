// pipov stability matrix, case subpixel-moving: A thin bar that no pixel centre sees, only antialiasing sub-samples (the user's threshold 0 supersamples every pixel): one sample per pixel misses it.
#version 3.7;
global_settings { assumed_gamma 1.0 }
// One unit a pixel: pixel centres at half units, pixel edges at whole ones.
camera { orthographic location <0, 0, -10> direction z right x * 64 up y * 48 }
background { color rgb 0.2 }
// No light: nothing casts a shadow that pixel centres would see.
box { <-24, -16, 2>, <24, 16, 3> pigment { color rgb <0.3, 0.4, 0.5> } finish { ambient 1 diffuse 0 } }
// Half a pixel wide, on the edge between two pixel columns, four columns further each frame.
box { <-16 + 8 * clock - 0.25, -12, 0>, <-16 + 8 * clock + 0.25, 12, 1> pigment { color rgb 1 } finish { ambient 1 diffuse 0 } }
