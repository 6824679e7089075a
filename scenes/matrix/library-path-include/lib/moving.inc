// Found through Library_Path by library-path-include.pov: the dynamic object, moved by clock.
#declare Moving = sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5
  pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
