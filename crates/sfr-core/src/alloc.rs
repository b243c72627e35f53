//! The global allocator of sfr's binaries: large arrays on transparent huge pages.
//!
//! A field of a 4096² grid is 134 MB. The system allocator maps each such array afresh
//! and the kernel then takes one page fault per 4 KiB page on first touch: 33 000 faults
//! per field, several hundred thousand per prediction, and in a virtual machine each
//! costs microseconds. On this project's 2-core VM, the whole 4096² prediction spent
//! 3–5 s of its 6–7 s in the kernel (theory §4.8).
//!
//! [`LargePages`] serves every allocation of at least [`LARGE_BYTES`] from its own
//! anonymous mapping, aligned to 2 MiB and advised `MADV_HUGEPAGE`, so the kernel backs
//! it with 2 MiB pages (512 times fewer faults) wherever transparent huge pages are
//! `madvise` or `always`; where they are `never`, the advice is a no-op and the mapping
//! behaves like the system allocator's. Growth and shrinkage use `mremap`, which moves
//! page tables instead of copying. Everything smaller goes to [`std::alloc::System`].
//! The allocator holds no state: calls from different threads share nothing.
//!
//! Install it in a binary (the Python extension and the benches do) with
//! `#[global_allocator] static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ptr;

/// Allocations of at least this many bytes get their own huge-page mapping (4 MiB: two
/// huge pages; a 1024-cell row of `f64` and anything smaller stays with the system heap).
pub const LARGE_BYTES: usize = 4 << 20;

/// The huge-page size the mappings are aligned to (x86-64 and aarch64 with 4 KiB pages).
const HUGE: usize = 2 << 20;

/// The base page size mappings are rounded to; alignments above it go to the system.
const PAGE: usize = 4096;

/// The allocator: see the module documentation.
#[derive(Debug, Clone, Copy, Default)]
pub struct LargePages;

/// Whether a block is served by its own mapping (on Linux only: elsewhere `LargePages`
/// is the system allocator).
fn is_large(size: usize, align: usize) -> bool {
    cfg!(target_os = "linux") && size >= LARGE_BYTES && align <= PAGE
}

fn round_up(n: usize, to: usize) -> Option<usize> {
    n.checked_add(to - 1).map(|m| m & !(to - 1))
}

#[cfg(target_os = "linux")]
mod os {
    use super::{round_up, HUGE, PAGE};
    use std::ptr;

    /// A fresh zeroed mapping of `size` bytes (rounded up to pages), its start aligned to
    /// 2 MiB and advised for huge pages; null if the kernel refuses.
    pub(super) unsafe fn map(size: usize) -> *mut u8 {
        let Some(len) = round_up(size, PAGE) else { return ptr::null_mut() };
        let Some(over) = len.checked_add(HUGE) else { return ptr::null_mut() };
        let raw = libc::mmap(
            ptr::null_mut(),
            over,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        );
        if raw == libc::MAP_FAILED {
            return ptr::null_mut();
        }
        // trim the mapping to [start, start + len), start the first 2 MiB boundary
        let base = raw as usize;
        let start = (base + HUGE - 1) & !(HUGE - 1);
        let head = start - base;
        let tail = over - head - len;
        if head > 0 {
            libc::munmap(raw, head);
        }
        if tail > 0 {
            libc::munmap((start + len) as *mut libc::c_void, tail);
        }
        advise(start as *mut u8, len);
        start as *mut u8
    }

    /// Advises `[p, p + len)` for transparent huge pages (best effort: a kernel without them
    /// refuses, and the mapping keeps its small pages).
    pub(super) unsafe fn advise(p: *mut u8, len: usize) {
        libc::madvise(p as *mut libc::c_void, len, libc::MADV_HUGEPAGE);
    }

    pub(super) unsafe fn unmap(p: *mut u8, size: usize) {
        if let Some(len) = round_up(size, PAGE) {
            libc::munmap(p as *mut libc::c_void, len);
        }
    }

    /// `mremap` of a mapping from `old_len` to `new_len` bytes (both multiples of a page),
    /// advised again; null if the kernel refuses.
    pub(super) unsafe fn remap(p: *mut u8, old_len: usize, new_len: usize) -> *mut u8 {
        let q = libc::mremap(p as *mut libc::c_void, old_len, new_len, libc::MREMAP_MAYMOVE);
        if q == libc::MAP_FAILED {
            return ptr::null_mut();
        }
        advise(q as *mut u8, new_len);
        q as *mut u8
    }
}

/// Elsewhere no block is large ([`is_large`] is false), and these are never called.
#[cfg(not(target_os = "linux"))]
mod os {
    pub(super) unsafe fn map(_: usize) -> *mut u8 {
        std::ptr::null_mut()
    }
    pub(super) unsafe fn unmap(_: *mut u8, _: usize) {}
    pub(super) unsafe fn remap(_: *mut u8, _: usize, _: usize) -> *mut u8 {
        std::ptr::null_mut()
    }
}

unsafe impl GlobalAlloc for LargePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if is_large(layout.size(), layout.align()) {
            os::map(layout.size())
        } else {
            System.alloc(layout)
        }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if is_large(layout.size(), layout.align()) {
            os::map(layout.size()) // anonymous mappings are zero
        } else {
            System.alloc_zeroed(layout)
        }
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        if is_large(layout.size(), layout.align()) {
            os::unmap(p, layout.size())
        } else {
            System.dealloc(p, layout)
        }
    }

    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let align = layout.align();
        match (is_large(layout.size(), align), is_large(new_size, align)) {
            (false, false) => System.realloc(p, layout, new_size),
            (true, true) => {
                let (Some(old_len), Some(new_len)) = (round_up(layout.size(), PAGE), round_up(new_size, PAGE)) else {
                    return ptr::null_mut();
                };
                if old_len == new_len {
                    return p;
                }
                os::remap(p, old_len, new_len)
            }
            _ => {
                // across the threshold: a fresh block of the other kind, then a copy
                let new_layout = Layout::from_size_align_unchecked(new_size, align);
                let q = self.alloc(new_layout);
                if !q.is_null() {
                    ptr::copy_nonoverlapping(p, q, layout.size().min(new_size));
                    self.dealloc(p, layout);
                }
                q
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fill(p: *mut u8, n: usize, seed: u8) {
        for i in (0..n).step_by(4093) {
            unsafe { *p.add(i) = (i as u8).wrapping_add(seed) }
        }
    }

    fn check(p: *const u8, n: usize, seed: u8) {
        for i in (0..n).step_by(4093) {
            assert_eq!(unsafe { *p.add(i) }, (i as u8).wrapping_add(seed), "byte {i} of {n}");
        }
    }

    #[test]
    fn large_blocks_are_aligned_zeroed_and_keep_their_bytes_through_realloc() {
        let a = LargePages;
        // small -> large -> larger -> large -> small, with the contents carried along
        let sizes = [1000, LARGE_BYTES - 1, LARGE_BYTES, 3 * LARGE_BYTES + 17, LARGE_BYTES + 5, 5000, 64];
        unsafe {
            let l0 = Layout::from_size_align(sizes[0], 8).unwrap();
            let mut p = a.alloc_zeroed(l0);
            assert!(!p.is_null());
            assert!((0..sizes[0]).all(|i| *p.add(i) == 0));
            fill(p, sizes[0], 3);
            let mut layout = l0;
            for &s in &sizes[1..] {
                let keep = layout.size().min(s);
                let fresh = !is_large(layout.size(), 8);
                p = a.realloc(p, layout, s);
                assert!(!p.is_null(), "realloc to {s}");
                check(p, keep, 3);
                layout = Layout::from_size_align(s, 8).unwrap();
                if fresh && is_large(s, 8) {
                    assert_eq!(p as usize % HUGE, 0, "a large block starts on a huge page");
                }
                fill(p, s, 3);
            }
            a.dealloc(p, layout);

            let big = Layout::from_size_align(2 * LARGE_BYTES, 64).unwrap();
            let z = a.alloc_zeroed(big);
            assert!(!z.is_null() && (!is_large(big.size(), 64) || z as usize % HUGE == 0));
            assert!((0..big.size()).step_by(511).all(|i| *z.add(i) == 0));
            a.dealloc(z, big);

            // alignments above a page are the system's, whatever the size
            let odd = Layout::from_size_align(LARGE_BYTES, 2 * PAGE).unwrap();
            let q = a.alloc(odd);
            assert!(!q.is_null() && q as usize % (2 * PAGE) == 0);
            a.dealloc(q, odd);
        }
    }

    #[test]
    fn vectors_in_many_threads_share_nothing() {
        let handles: Vec<_> = (0..4)
            .map(|t| {
                std::thread::spawn(move || {
                    let a = LargePages;
                    for round in 0..8usize {
                        let n = LARGE_BYTES + round * 12345 + t;
                        unsafe {
                            let l = Layout::from_size_align(n, 8).unwrap();
                            let p = a.alloc(l);
                            assert!(!p.is_null());
                            fill(p, n, t as u8);
                            check(p, n, t as u8);
                            a.dealloc(p, l);
                        }
                    }
                })
            })
            .collect();
        for h in handles {
            h.join().unwrap();
        }
    }
}
