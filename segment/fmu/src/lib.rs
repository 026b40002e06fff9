//! The AnkleSegment FMU's shared library: the 44 C symbols of FMI 2.0 for the
//! model library's [`ankle_segment::AnkleSegment`].

fmi2::export!(ankle_segment::AnkleSegment);
