#pragma once
/// Process-wide memory settings for lamina's programs (the CLI, the benchmarks).

namespace lamina {

/// Keeps memory that is freed inside the process for the next allocation, instead of giving
/// large blocks back to the system. Every cut and every remesh rebuilds arrays of the same
/// sizes (the model, the solver's matrices: tens of megabytes at 10 K triangles), and memory
/// fresh from the system costs a page fault per 4 KiB to touch; measured on the development
/// machine, that was most of a rebuild. Call once, at the start of main. A no-op where the C
/// library has no such setting.
void keep_freed_memory();

}  // namespace lamina
