//! Stage 7: reports and plots. SVG figures drawn with plotters (the only plotters user):
//! workspace maps of an evaluation and self-motion plots.

pub mod junit;
pub mod motion;
pub mod plot;
pub mod sarif;
pub mod scatter;
pub mod study;
