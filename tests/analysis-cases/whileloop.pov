#declare N = int(clock * 10);
#declare I = 0;
#while (I < N)
  sphere { <I, 0, 0>, 0.1 }
  #declare I = I + 1;
#end
#declare I = 0;
#while (I < 5)
  box { <I, 0, 0>, <I + 0.5, 1, 1> }
  #declare I = I + 1;
#end
union {
  #declare J = 0;
  #while (J < 4)
    cylinder { 0, y, 0.1 translate x*J }
    #declare J = J + 1;
  #end
}
#declare K = 0;
#declare Stop = 3;
#while (K < Stop)
  #declare K = K + 1;
  #if (K = 2) #declare Stop = clock; #end
#end
sphere { <K, 0, 0>, 1 }
