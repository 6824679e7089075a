// Reads positions from a data file (reading is no side effect: frames render in parallel).
#version 3.7;
#fopen Data "positions.txt" read
#declare I = 0;
#while (I <= frame_number)
  #read (Data, X)
  #declare I = I + 1;
#end
#fclose Data
camera { location <0, 0, -4> look_at 0 }
light_source { <3, 3, -3> color rgb 1 }
sphere { <X, 0, 0>, 0.7 pigment { color rgb <0.4, 1, 0.4> } }
