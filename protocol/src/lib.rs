//! Wire types and channels (to be written).
