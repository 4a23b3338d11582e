//! (in progress) The C-ABI surface of the runtime; `no_std` on wasm32.
#![cfg_attr(target_arch = "wasm32", no_std)]
