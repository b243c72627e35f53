//! Small shared pieces of the parallel kernels.

/// A raw pointer that may cross threads, for kernels whose tasks write provably
/// disjoint parts of one array (the red–black sweep's cells of one colour, the ADI
/// column sweep's column strips). Each use states why its writes are disjoint.
#[derive(Clone, Copy)]
pub(crate) struct SyncPtr(pub(crate) *mut f64);
// SAFETY: only dereferenced by tasks that write disjoint cells (see the uses).
unsafe impl Send for SyncPtr {}
unsafe impl Sync for SyncPtr {}

/// Elements per task of [`first_index`]: each chunk is tested by a branch-free fold
/// (which the compiler vectorises), and only the first chunk holding a match is searched
/// element by element.
const FIND_CHUNK: usize = 1 << 14;

/// The smallest index `k` with `hit(&a[k])`, in parallel: `a.iter().position(hit)`
/// for any number of threads. Rayon's `position_first` on the elements themselves
/// checks the shared best index between every two elements (profiled at 4096²: a
/// third of the whole prediction's samples went to those checks); here it runs over
/// chunks.
pub(crate) fn first_index<T: Sync>(a: &[T], hit: impl Fn(&T) -> bool + Sync) -> Option<usize> {
    use rayon::prelude::*;
    let c = a.par_chunks(FIND_CHUNK).position_first(|c| c.iter().fold(false, |any, v| any | hit(v)))?;
    let o = c * FIND_CHUNK;
    a[o..].iter().position(&hit).map(|k| o + k)
}

/// [`first_index`] over two slices of the same length, element by element.
pub(crate) fn first_index_zip<A: Sync, B: Sync>(
    a: &[A],
    b: &[B],
    hit: impl Fn(&A, &B) -> bool + Sync,
) -> Option<usize> {
    use rayon::prelude::*;
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let c = a
        .par_chunks(FIND_CHUNK)
        .zip(b.par_chunks(FIND_CHUNK))
        .position_first(|(ca, cb)| ca.iter().zip(cb).fold(false, |any, (x, y)| any | hit(x, y)))?;
    let o = c * FIND_CHUNK;
    a[o..].iter().zip(&b[o..]).position(|(x, y)| hit(x, y)).map(|k| o + k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_index_is_the_sequential_position() {
        let n = 5 * FIND_CHUNK + 17;
        let mut a = vec![0.0f64; n];
        assert_eq!(first_index(&a, |v| !v.is_finite()), None);
        for &k in &[n - 1, 3 * FIND_CHUNK, 3 * FIND_CHUNK - 1, 0] {
            a[k] = f64::NAN;
            assert_eq!(first_index(&a, |v| !v.is_finite()), Some(k));
        }
        let m: Vec<bool> = (0..n).map(|k| k % 2 == 1).collect();
        // the NaN at 0 is masked out; the next one is at 3 CHUNK - 1 (odd)
        assert_eq!(first_index_zip(&a, &m, |v, on| *on && !v.is_finite()), Some(3 * FIND_CHUNK - 1));
        assert_eq!(first_index::<f64>(&[], |_| true), None);
    }
}
