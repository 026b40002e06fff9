//! The AnkleSegment FMU's FMI 3.0 shared library: the FMI 3.0 C symbols for
//! the model library's [`ankle_segment::AnkleSegment`] (the same model as the 2.0 library).

fmi3::export!(ankle_segment::AnkleSegment);
