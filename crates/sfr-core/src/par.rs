//! Small shared pieces of the parallel kernels.

/// A raw pointer that may cross threads, for kernels whose tasks write provably
/// disjoint parts of one array (the red–black sweep's cells of one colour, the ADI
/// column sweep's column strips). Each use states why its writes are disjoint.
#[derive(Clone, Copy)]
pub(crate) struct SyncPtr(pub(crate) *mut f64);
// SAFETY: only dereferenced by tasks that write disjoint cells (see the uses).
unsafe impl Send for SyncPtr {}
unsafe impl Sync for SyncPtr {}
