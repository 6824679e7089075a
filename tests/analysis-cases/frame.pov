#declare Show = yes;
#if (frame_number = 3)
  sphere { 0, 1 }
#else
  box { -1, 1 }
#end
#if (Show)
  cone { 0, 1, y, 0 }
#end
#switch (frame_number)
  #case (1)
    torus { 1, 0.2 }
  #break
#end
#for (I, 0, 3)
  disc { <I, 0, 0>, y, 1 }
#end
#for (I, 0, clock * 4)
  triangle { 0, x, y }
#end
