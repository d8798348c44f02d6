//! Thread contact: Hertz stiffness of one flank ([`hertz`]), the per-flank law with clearance,
//! interference and damping ([`flank`]), and the machining errors of every thread ([`errors`]).

pub mod capacity;
pub mod ellipse;
pub mod errors;
pub mod flank;
pub mod hertz;
pub mod pair;
pub mod tooth;
