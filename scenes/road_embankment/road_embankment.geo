// The road embankment of road_embankment.toml drawn for the import path
// (road_embankment_geo.toml). x = 0 at the crest centre, y = 0 at the toe level.
// Slopes 1:1.5 with a 2 m berm at 3 m on each side: the crest edge at x = 5, the foot of
// the upper slope at 5 + 1.5 * 3 = 9.5, the berm to 11.5, the toe at 11.5 + 4.5 = 16.
Point(1) = {-16, 0, 0};     // toe_left
Point(2) = {16, 0, 0};      // toe_right
Point(3) = {11.5, 3, 0};
Point(4) = {9.5, 3, 0};
Point(5) = {5, 6, 0};       // crest_right
Point(6) = {0, 6, 0};       // crest_center
Point(7) = {-5, 6, 0};      // crest_left
Point(8) = {-9.5, 3, 0};
Point(9) = {-11.5, 3, 0};
Point(10) = {-24, 0, 0};
Point(11) = {24, 0, 0};
Point(12) = {-24, -4, 0};
Point(13) = {24, -4, 0};
Point(14) = {-24, -9, 0};
Point(15) = {24, -9, 0};

// Embankment
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 7};
Line(7) = {7, 8};
Line(8) = {8, 9};
Line(9) = {9, 1};
// Clay: ground beyond the toes, sides, interface with the sand
Line(10) = {2, 11};
Line(11) = {11, 13};
Line(12) = {13, 12};
Line(13) = {12, 10};
Line(14) = {10, 1};
// Sand
Line(15) = {13, 15};
Line(16) = {15, 14};
Line(17) = {14, 12};

Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7, 8, 9};
Plane Surface(1) = {1};
Curve Loop(2) = {-1, -14, -13, -12, -11, -10};
Plane Surface(2) = {2};
Curve Loop(3) = {12, -17, -16, -15};
Plane Surface(3) = {3};

Physical Surface("embankment") = {1};
Physical Surface("clay") = {2};
Physical Surface("sand") = {3};
Physical Curve("base") = {16};
Physical Curve("left") = {13, 17};
Physical Curve("right") = {11, 15};
Physical Curve("surface") = {2, 3, 4, 5, 6, 7, 8, 9, 10, 14};
Physical Point("crest_center") = {6};
Physical Point("crest_left") = {7};
Physical Point("crest_right") = {5};
Physical Point("toe_left") = {1};
Physical Point("toe_right") = {2};
