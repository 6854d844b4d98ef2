//! The pendulum example's figure: angle, cart position and force over time (PNG and SVG), of
//! a swing-up run by [`mppi_problems::pendulum`].

pub mod figures;
