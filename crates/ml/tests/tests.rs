//! Integration tests of granclust-ml: against the scikit-learn / XGBoost reference run, the
//! bundle round trip, and bad input.

mod bad_input;
mod baseline;
mod bundle;
mod common;
mod reference;
