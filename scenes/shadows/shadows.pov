// Shadows: a ball bounces on the left of a matte still life (plaster, stone and wood under a
// soft area light); nothing in the scene reflects, refracts or is transparent. The case of the
// shadow-volume model (docs/INCREMENTAL.md): the static scene traces no ray beyond a camera
// ray's first hit, so the ball changes only the pixels that see it or its shadow volumes, and
// pipov bounds the marks by them. The static part is costly (soft shadows of many objects).
// Motion: the ball's height is a bounce (|sin|) of the clock.
#version 3.7;
global_settings { assumed_gamma 1.0 }

camera { location <0, 2.6, -7.5> look_at <0, 1.0, 0> angle 46 }
light_source { <-1, 12, -6> color rgb 1.0 area_light <1.6, 0, 0>, <0, 0, 1.6>, 5, 5 adaptive 1 }
light_source { <6, 5, -8> color rgb 0.3 shadowless }
background { color rgb <0.5, 0.55, 0.65> }

plane { y, 0
  pigment { wood turbulence 0.3 color_map { [0 color rgb <0.55, 0.35, 0.18>] [1 color rgb <0.35, 0.2, 0.1>] }
            scale <0.4, 0.4, 3> rotate <0, 80, 0> }
  finish { diffuse 0.8 }
}
plane { z, 5
  pigment { granite color_map { [0 color rgb <0.75, 0.72, 0.68>] [1 color rgb <0.45, 0.43, 0.42>] } scale 1.5 }
  finish { diffuse 0.7 }
}

// The still life on the right: stone spheres, a plaster bowl, a row of columns.
#declare Stone = texture { pigment { granite color_map { [0 color rgb <0.7, 0.65, 0.6>] [1 color rgb <0.3, 0.3, 0.32>] } scale 0.3 } finish { diffuse 0.75 } }
sphere { <1.1, 0.7, 0.6>, 0.7 texture { Stone } }
sphere { <2.3, 0.5, 0.2>, 0.5 texture { Stone } }
sphere { <1.8, 0.35, -0.8>, 0.35 pigment { color rgb <0.2, 0.4, 0.7> } finish { diffuse 0.8 } }
difference {
  sphere { <1.3, 0.6, 2.0>, 1.0 }
  sphere { <1.3, 0.6, 2.0>, 0.93 }
  plane { y, 0.9 }
  pigment { color rgb <0.9, 0.88, 0.82> } finish { diffuse 0.8 }
}
#declare I = 0;
#while (I < 6)
  cylinder { <0.5 + 0.45 * I, 0, 3.6>, <0.5 + 0.45 * I, 1.2 + 0.25 * mod(I, 3), 3.6>, 0.12
    texture { Stone } }
  #declare I = I + 1;
#end

// The bouncing ball, on the left.
#declare R = 0.28;
#declare Height = 1.6 * abs(sin(2 * pi * clock));
sphere { <-2.2, R + Height, -1.2>, R
  pigment { color rgb <0.9, 0.2, 0.1> }
  finish { diffuse 0.8 }
}
