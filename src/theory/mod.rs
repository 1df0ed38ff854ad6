//! Continuum theory of the wedge hopper: the Savage model (Eqs. 2-11, 20), the mu-I model
//! (Eqs. 12-19) and the correlation for A (Eq. 29).

pub mod correlation;
