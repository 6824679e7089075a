#declare A = clock;
#declare B = A * 2;
#declare C = 3;
sphere { <B, 0, 0>, 1 }
sphere { <C, 0, 0>, 1 }
#declare Pos = <0, B, 0>
#declare Ball = sphere { Pos, 1 }
object { Ball pigment { rgb 1 } }
#declare B = 1;
sphere { <B, 0, 0>, 0.5 }
#declare Arr = array[3] { 1, 2, 3 }
#declare Arr[1] = clock;
box { <Arr[0], 0, 0>, 1 }
