//! Placeholder: the iceoryx2 farm executor.
