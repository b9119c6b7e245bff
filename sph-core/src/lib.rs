//! Keyhole `sph-core` (work in progress: see the issue tracker).
