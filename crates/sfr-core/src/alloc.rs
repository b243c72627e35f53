//! The global allocator of sfr's binaries: large arrays on transparent huge pages.
//!
//! A field of a 4096² grid is 134 MB. The system allocator maps each such array afresh
//! and the kernel then takes one page fault per 4 KiB page on first touch: 33 000 faults
//! per field, several hundred thousand per prediction, and in a virtual machine each
//! costs microseconds. On this project's 2-core VM, the whole 4096² prediction spent
//! 3–5 s of its 6–7 s in the kernel (theory §4.8).
//!
//! On Linux with 4 KiB pages, [`LargePages`] serves every allocation of at least
//! [`LARGE_BYTES`] (alignment up to a page) from its own anonymous mapping, created
//! aligned to 2 MiB (a block moved by `mremap` may lose that) and advised
//! `MADV_HUGEPAGE`, so the kernel backs it with 2 MiB pages (512 times fewer faults)
//! wherever transparent huge pages are `madvise` or `always`; where they are `never`, the
//! advice is a no-op and the mapping behaves like the system allocator's. Growth and
//! shrinkage use `mremap`, which moves page tables instead of copying. Everything else
//! goes to [`std::alloc::System`].
//!
//! Freed large blocks are kept (up to [`CACHE_BLOCKS`] of them, [`CACHE_BYTES`] in all)
//! and handed to the next large allocation, resized by `mremap` if need be, and zeroed by
//! `memset` when zeroed memory is asked for: a pipeline frees and allocates fields of the
//! same size stage after stage, and a reused block takes no page faults at all (the
//! kernel's zeroing of fresh pages was 29 % of the 4096² prediction's CPU time even on
//! huge pages). An allocation always takes a kept block before it maps a new one, so the
//! kept blocks never raise the peak by more than what is kept at that moment.
//! [`release_cache`] returns them to the system. A program that hands its arrays to
//! others (the Python bindings: numpy frees them whenever the user drops them) calls
//! [`keep_within_scopes`] once; then the full cache is kept only while a [`CacheScope`]
//! is open (the bindings open one per call), and the last scope to close trims it to
//! [`IDLE_CACHE_BYTES`], so that little stays resident between calls while the next
//! call of the same size (a sweep, a repeated solve) still starts from warm memory. On
//! a virtual machine that reports freed pages to its host (this project's does), a page
//! given back costs a host fault on its next first touch: 0.56 GiB/s against 5–6 GiB/s
//! for a page the guest kept. The only state is the cache, a mutex-guarded list of free
//! blocks (no system call is made while it is locked), and the scope counter: no
//! allocation is shared between threads.
//!
//! Install it in a binary (the Python extension and the benches do) with
//! `#[global_allocator] static ALLOC: sfr_core::alloc::LargePages = sfr_core::alloc::LargePages;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ptr;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Whether freed blocks are kept only while a [`CacheScope`] is open.
static SCOPED: AtomicBool = AtomicBool::new(false);

/// Open [`CacheScope`]s.
static SCOPES: AtomicUsize = AtomicUsize::new(0);

/// From now on, keep the full cache of freed large blocks only while a [`CacheScope`] is
/// open, and at most [`IDLE_CACHE_BYTES`] otherwise (call once, before the first scope;
/// without it the full cache is always kept, as a benchmark wants).
pub fn keep_within_scopes() {
    SCOPED.store(true, Ordering::SeqCst);
}

/// While one is alive, freed large blocks are kept for reuse; the last one to drop
/// trims them to [`IDLE_CACHE_BYTES`]. Scopes nest and may be open in several threads.
#[derive(Debug)]
pub struct CacheScope(());

impl CacheScope {
    /// Opens a scope.
    pub fn enter() -> Self {
        SCOPES.fetch_add(1, Ordering::SeqCst);
        CacheScope(())
    }
}

impl Drop for CacheScope {
    fn drop(&mut self) {
        if SCOPES.fetch_sub(1, Ordering::SeqCst) == 1 {
            os::release_to(IDLE_CACHE_BYTES);
        }
    }
}

/// The bytes of freed blocks that may be kept now.
#[cfg_attr(not(target_os = "linux"), allow(dead_code))]
fn keep_limit() -> usize {
    if !SCOPED.load(Ordering::Relaxed) || SCOPES.load(Ordering::Relaxed) > 0 {
        CACHE_BYTES
    } else {
        IDLE_CACHE_BYTES
    }
}

/// Allocations of at least this many bytes get their own huge-page mapping (4 MiB: two
/// huge pages; a 1024-cell row of `f64` and anything smaller stays with the system heap).
pub const LARGE_BYTES: usize = 4 << 20;

/// At most this many freed large blocks are kept for reuse.
pub const CACHE_BLOCKS: usize = 16;

/// At most this many bytes of freed large blocks are kept for reuse (2 GiB: fifteen
/// fields of a 4096² grid, four of an 8192² one).
pub const CACHE_BYTES: usize = 2 << 30;

/// Under [`keep_within_scopes`], at most this many bytes are kept while no scope is open
/// (256 MiB: the fields of a 1024² prediction).
pub const IDLE_CACHE_BYTES: usize = 256 << 20;

/// The huge-page size the mappings are aligned to (x86-64 and aarch64 with 4 KiB pages).
#[cfg_attr(not(target_os = "linux"), allow(dead_code))]
const HUGE: usize = 2 << 20;

/// The base page size mappings are rounded to; alignments above it go to the system.
const PAGE: usize = 4096;

/// The allocator: see the module documentation.
#[derive(Debug, Clone, Copy, Default)]
pub struct LargePages;

/// Whether a block is served by its own mapping (on Linux with 4 KiB pages only:
/// elsewhere `LargePages` is the system allocator).
fn is_large(size: usize, align: usize) -> bool {
    size >= LARGE_BYTES && align <= PAGE && os::pages_are_4k()
}

fn round_up(n: usize, to: usize) -> Option<usize> {
    n.checked_add(to - 1).map(|m| m & !(to - 1))
}

#[cfg(target_os = "linux")]
mod os {
    use super::{keep_limit, round_up, CACHE_BLOCKS, HUGE, PAGE};
    use std::ptr;
    use std::sync::atomic::{AtomicU8, Ordering};
    use std::sync::Mutex;

    /// Whether the kernel's pages are 4 KiB, read once: 0 not yet, 1 yes, 2 no (an
    /// aarch64 kernel with 16 or 64 KiB pages: the rounding and 2 MiB trimming here assume
    /// 4 KiB, so there every block goes to the system allocator).
    static PAGES_4K: AtomicU8 = AtomicU8::new(0);

    pub(super) fn pages_are_4k() -> bool {
        match PAGES_4K.load(Ordering::Relaxed) {
            1 => true,
            2 => false,
            _ => {
                // SAFETY: sysconf only reads a constant of the system
                let ok = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } == PAGE as libc::c_long;
                PAGES_4K.store(if ok { 1 } else { 2 }, Ordering::Relaxed);
                ok
            }
        }
    }

    /// Freed mappings `(start, length)` kept for reuse.
    struct Cache {
        blocks: [(usize, usize); CACHE_BLOCKS],
        n: usize,
        bytes: usize,
    }

    static CACHE: Mutex<Cache> = Mutex::new(Cache { blocks: [(0, 0); CACHE_BLOCKS], n: 0, bytes: 0 });

    fn cache() -> std::sync::MutexGuard<'static, Cache> {
        // the cache holds plain numbers: a panic elsewhere cannot leave it inconsistent
        CACHE.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A kept block for `len` bytes (a multiple of a page), resized to it, with the
    /// number of its leading bytes that were in use before (and may not be zero); null
    /// if none is kept or the resize fails.
    unsafe fn take(len: usize) -> (*mut u8, usize) {
        let mut c = cache();
        if c.n == 0 {
            return (ptr::null_mut(), 0);
        }
        // the exact length, else the smallest longer one, else the longest
        let n = c.n;
        let pick = (0..n)
            .min_by_key(|&i| {
                let l = c.blocks[i].1;
                if l >= len {
                    (0, l)
                } else {
                    (1, usize::MAX - l)
                }
            })
            .unwrap_or(0);
        let (p, old) = c.blocks[pick];
        c.blocks[pick] = c.blocks[n - 1];
        c.n -= 1;
        c.bytes -= old;
        drop(c);
        if old == len {
            return (p as *mut u8, len);
        }
        let q = remap(p as *mut u8, old, len);
        if q.is_null() {
            libc::munmap(p as *mut libc::c_void, old);
            return (ptr::null_mut(), 0);
        }
        (q, old.min(len))
    }

    /// A block of `size` bytes, zeroed if `zeroed`: a kept one if any, else a new mapping.
    pub(super) unsafe fn obtain(size: usize, zeroed: bool) -> *mut u8 {
        let Some(len) = round_up(size, PAGE) else { return ptr::null_mut() };
        let (p, used) = take(len);
        if p.is_null() {
            return map(len);
        }
        if zeroed {
            ptr::write_bytes(p, 0, used);
        }
        p
    }

    /// Keeps a freed block for reuse, or unmaps it if the cache is full.
    pub(super) unsafe fn give_back(p: *mut u8, size: usize) {
        let Some(len) = round_up(size, PAGE) else { return };
        let mut c = cache();
        if c.n < CACHE_BLOCKS && c.bytes + len <= keep_limit() {
            let n = c.n;
            c.blocks[n] = (p as usize, len);
            c.n += 1;
            c.bytes += len;
            return;
        }
        drop(c);
        libc::munmap(p as *mut libc::c_void, len);
    }

    /// Unmaps kept blocks, the last kept first, until at most `max_bytes` are kept.
    pub(super) fn release_to(max_bytes: usize) {
        // taken out under the lock, unmapped after it (no system call while it is held)
        let mut out = [(0usize, 0usize); CACHE_BLOCKS];
        let mut m = 0;
        {
            let mut c = cache();
            while c.n > 0 && c.bytes > max_bytes {
                out[m] = c.blocks[c.n - 1];
                m += 1;
                c.n -= 1;
                c.bytes -= out[m - 1].1;
            }
        }
        for &(p, len) in &out[..m] {
            // SAFETY: kept blocks are mappings of this module that nothing else holds
            unsafe { libc::munmap(p as *mut libc::c_void, len) };
        }
    }

    /// A fresh zeroed mapping of `len` bytes (a multiple of a page), its start aligned to
    /// 2 MiB and advised for huge pages; null if the kernel refuses.
    pub(super) unsafe fn map(len: usize) -> *mut u8 {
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
    pub(super) unsafe fn obtain(_: usize, _: bool) -> *mut u8 {
        std::ptr::null_mut()
    }
    pub(super) unsafe fn give_back(_: *mut u8, _: usize) {}
    pub(super) fn release_to(_: usize) {}
    pub(super) fn pages_are_4k() -> bool {
        false
    }
    pub(super) unsafe fn remap(_: *mut u8, _: usize, _: usize) -> *mut u8 {
        std::ptr::null_mut()
    }
}

/// Returns the freed large blocks kept for reuse to the system (see the module
/// documentation); the blocks in use are untouched. Safe to call at any time from any
/// thread.
pub fn release_cache() {
    os::release_to(0)
}

unsafe impl GlobalAlloc for LargePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if is_large(layout.size(), layout.align()) {
            os::obtain(layout.size(), false)
        } else {
            System.alloc(layout)
        }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if is_large(layout.size(), layout.align()) {
            os::obtain(layout.size(), true)
        } else {
            System.alloc_zeroed(layout)
        }
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        if is_large(layout.size(), layout.align()) {
            os::give_back(p, layout.size())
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
    use std::sync::Mutex;

    /// The cache is global: these tests run one at a time, so each sees what it did.
    static SERIAL: Mutex<()> = Mutex::new(());

    fn serial() -> std::sync::MutexGuard<'static, ()> {
        SERIAL.lock().unwrap_or_else(|e| e.into_inner())
    }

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
    fn large_blocks_are_page_aligned_zeroed_and_keep_their_bytes_through_realloc() {
        let _s = serial();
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
                    assert_eq!(p as usize % PAGE, 0, "a large block starts on a page");
                }
                fill(p, s, 3);
            }
            a.dealloc(p, layout);

            let big = Layout::from_size_align(2 * LARGE_BYTES, 64).unwrap();
            let z = a.alloc_zeroed(big);
            assert!(!z.is_null() && z as usize % 64 == 0);
            assert!((0..big.size()).step_by(511).all(|i| *z.add(i) == 0));
            a.dealloc(z, big);

            // alignments above a page are the system's, whatever the size
            let odd = Layout::from_size_align(LARGE_BYTES, 2 * PAGE).unwrap();
            let q = a.alloc(odd);
            assert!(!q.is_null() && q as usize % (2 * PAGE) == 0);
            a.dealloc(q, odd);
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn new_mappings_start_on_a_huge_page() {
        assert!(os::pages_are_4k(), "the x86-64 CI machine has 4 KiB pages");
        unsafe {
            let p = os::map(2 * HUGE + PAGE);
            assert!(!p.is_null() && p as usize % HUGE == 0);
            libc::munmap(p as *mut libc::c_void, 2 * HUGE + PAGE);
        }
    }

    #[test]
    fn kept_blocks_come_back_zeroed_when_asked_and_resized() {
        let _s = serial();
        let a = LargePages;
        unsafe {
            release_cache();
            for (first, second) in
                [(LARGE_BYTES, LARGE_BYTES), (3 * LARGE_BYTES, LARGE_BYTES + 1), (LARGE_BYTES, 5 * LARGE_BYTES)]
            {
                let l1 = Layout::from_size_align(first, 8).unwrap();
                let p = a.alloc(l1);
                assert!(!p.is_null());
                ptr::write_bytes(p, 0xAB, first); // dirty every byte, then free: the block is kept
                a.dealloc(p, l1);
                let l2 = Layout::from_size_align(second, 8).unwrap();
                let q = a.alloc_zeroed(l2);
                assert!(!q.is_null());
                if first == second {
                    assert_eq!(p, q, "the kept block of the same length is handed back");
                }
                assert!((0..second).all(|i| *q.add(i) == 0), "{first} -> {second}: not zeroed");
                fill(q, second, 9);
                check(q, second, 9);
                a.dealloc(q, l2);
            }
            release_cache();
            let l = Layout::from_size_align(LARGE_BYTES, 8).unwrap();
            let p = a.alloc_zeroed(l);
            assert!(!p.is_null() && (0..LARGE_BYTES).step_by(97).all(|i| *p.add(i) == 0));
            a.dealloc(p, l);
        }
    }

    #[test]
    fn vectors_in_many_threads_share_nothing() {
        let _s = serial();
        // each thread holds several blocks at once, all threads meet at a barrier, and
        // only then checks its blocks: a block handed to two threads would be overwritten
        let barrier = std::sync::Arc::new(std::sync::Barrier::new(4));
        let handles: Vec<_> = (0..4)
            .map(|t| {
                let barrier = barrier.clone();
                std::thread::spawn(move || {
                    let a = LargePages;
                    for round in 0..4usize {
                        let held: Vec<(*mut u8, Layout)> = (0..3)
                            .map(|b| {
                                let n = LARGE_BYTES + (round * 3 + b) * 12345 + t;
                                let l = Layout::from_size_align(n, 8).unwrap();
                                let p = unsafe { a.alloc(l) };
                                assert!(!p.is_null());
                                fill(p, n, (t * 16 + b) as u8);
                                (p, l)
                            })
                            .collect();
                        barrier.wait();
                        for (b, &(p, l)) in held.iter().enumerate() {
                            check(p, l.size(), (t * 16 + b) as u8);
                        }
                        barrier.wait();
                        for (p, l) in held {
                            unsafe { a.dealloc(p, l) }; // into the cache, taken again next round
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
