SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 0.02, 0.02, 0.01};
MeshSize{ PointsOf{ Volume{1}; } } = 0.01;
Physical Surface("floor") = {5};
Physical Volume("slab") = {1};
