//! Keyhole `surface-recon` (work in progress: see the issue tracker).
