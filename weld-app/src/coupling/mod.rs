//! The co-simulation coupling between the SPH melt and the ray tracer
//! (paper Section 2.2): absorbed power per capillary triangle → heat-source
//! particles at the triangle centres, spread into the SPH particles with the
//! kernel ([`heat_deposit`]); and the capillary depth measured from the
//! particles ([`capillary_depth`]).

pub mod capillary_depth;
pub mod cell_grid;
pub mod heat_deposit;
pub mod laser_heat;
