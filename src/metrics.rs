//! Image error metrics (being written).
