//! The car-lap example's figure: track, obstacles, driven path and speed (PNG and SVG), of a
//! lap run by [`mppi_problems::car_lap`].

pub mod figures;
