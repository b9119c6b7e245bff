//! Keyhole `optics` (work in progress: see the issue tracker).
