// pipov: static
sphere { <clock, 0, 0>, 1 }
box { -1, 1 } // pipov: dynamic
/* A note about the cone.
   pipov: dynamic */
cone { 0, 1, y, 0 }
// pipov: static
#declare Wobble = clock * 0;
torus { Wobble + 1, 0.1 }
// pipov: dynamic
#declare Unused = 1;
cylinder { 0, y, 1 } // pipov: static but nothing to force
// pipov: static

disc { <clock, 0, 0>, y, 1 }
