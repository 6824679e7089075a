// Magglass (after the pipov paper, section 4): a checkered ground over which a ball and a
// magnifying glass move from left to right and back. Static camera and lights; the
// refraction in the lens changes large parts of the image in every frame.
// Motion: a #declare chain turns clock into a ping-pong position; the lens is a #macro.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 10 }

camera { location <0, 7.5, -5.0> look_at <0, 0, 0.4> angle 55 }
light_source { <-5, 12, -6> color rgb 1.0 area_light <1.2, 0, 0>, <0, 0, 1.2>, 4, 4 adaptive 1 }
light_source { <7, 8, -10> color rgb 0.3 shadowless }
background { color rgb <0.6, 0.7, 0.9> }

// Checkered ground.
plane { y, 0
  pigment { checker color rgb <0.95, 0.9, 0.75> color rgb <0.1, 0.25, 0.5> scale 0.5 }
  finish { diffuse 0.85 }
}

// The #declare chain: clock -> phase -> ping-pong 0..1..0 -> eased -> x position.
#declare Phase = 2 * clock;                              // 0 .. 2
#declare Swing = (Phase < 1 ? Phase : 2 - Phase);        // 0 .. 1 .. 0
#declare Eased = (1 - cos(pi * Swing)) / 2;              // smooth start and stop
#declare PosX  = -2.6 + 5.2 * Eased;                     // left .. right .. left

// A magnifying glass: a biconvex lens (intersection of two spheres), a metal rim and a
// handle, lying tilted above the ground at position Pos.
#macro MagnifyingGlass(Pos, LensR, Tilt)
  #local Thick = 0.12;
  #local SR = (LensR * LensR + Thick * Thick) / (2 * Thick);  // sphere radius for that bulge
  union {
    intersection {
      sphere { <0, SR - Thick, 0>, SR }
      sphere { <0, -(SR - Thick), 0>, SR }
      texture { pigment { color rgbf <0.98, 1, 0.98, 0.95> }
                finish { ambient 0 diffuse 0 specular 0.8 roughness 0.002 reflection 0.04 } }
      interior { ior 1.5 }
      // POV-Ray bounds an intersection by its spheres' boxes (8.4 units wide for a lens 2
      // wide); a tight bound keeps the lens's box, and so pipov's marks, to the lens.
      bounded_by { cylinder { <0, -Thick - 0.001, 0>, <0, Thick + 0.001, 0>, LensR + 0.001 } }
    }
    torus { LensR, 0.06
      texture { pigment { color rgb <0.75, 0.6, 0.3> } finish { metallic phong 0.8 reflection 0.3 } } }
    cylinder { <LensR + 0.04, 0, 0>, <LensR + 1.6, 0, 0>, 0.09
      texture { pigment { color rgb <0.35, 0.12, 0.05> } finish { phong 0.5 } } }
    rotate <0, 0, Tilt>
    rotate <0, -20, 0>
    translate Pos
  }
#end

MagnifyingGlass(<PosX, 1.1, -0.6>, 1.0, -6)

// The ball travels with the lens, a little behind it.
sphere { 0, 0.55
  texture { pigment { color rgb <0.85, 0.2, 0.15> } finish { phong 0.7 reflection 0.1 } }
  translate <PosX + 0.2, 0.55, 1.6>
}
