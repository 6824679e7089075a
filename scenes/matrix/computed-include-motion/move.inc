// Included through a computed name by computed-include-motion.pov: the dynamic object.
#declare Moving = sphere { <-2 + 4 * clock, 0.5, -0.5>, 0.5
  pigment { color rgb <0.2, 0.5, 0.9> } finish { phong 0.6 } }
