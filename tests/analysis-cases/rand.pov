#declare S = seed(1);
#declare R2 = seed(2);
#declare T = seed(frame_number);
sphere { <rand(S), 0, 0>, 1 }
#declare N = clock * 5;
#declare I = 0;
#while (I < N)
  #declare X = rand(S);
  #declare I = I + 1;
#end
box { <rand(S), 0, 0>, 1 }
cone { <rand(R2), 0, 0>, 1, y, 0 }
torus { rand(T), 0.1 }
