//! End-to-end tests of the explorer (one binary, modules beside it).

mod boundary;
mod gp_reference;
mod oracle;
