//! The engine boundary: exported C entry points and the safe wrapper over the callback table.
