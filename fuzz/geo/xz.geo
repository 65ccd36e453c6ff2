lc = 0.01;
Point(1) = {0, 0, 0, lc}; Point(2) = {0.03, 0, 0, lc}; Point(3) = {0.03, 0, 0.02, lc}; Point(4) = {0, 0, 0.02, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Curve("axis") = {4}; Physical Surface("slab") = {1};
