//! Large output buffers.
//!
//! A 10^6-node face-gear grid writes ~120 MB of columns. Backed by 4 KiB
//! pages that is ~30,000 first-touch page faults per call; on a virtual
//! machine each costs microseconds (measured on the 2-core test VM: ~80 ms
//! per call on one thread, against ~350 ms of Newton solves), and how many of
//! them a call takes depends on the allocator's state, so the call time
//! scatters. Transparent huge pages (2 MiB) cut the faults 512-fold. numpy
//! asks for them the same way for its own arrays of 4 MiB and more
//! (`madvise(MADV_HUGEPAGE)` in numpy's data allocator). Where the kernel
//! has THP disabled (or on other systems) the advice is a no-op.

/// Buffers at least this large get the advice (numpy's threshold).
const HUGE_ADVICE_BYTES: usize = 4 << 20;
const HUGE_PAGE: usize = 2 << 20;

/// A vector with capacity for n items whose memory the kernel is advised to
/// back with transparent huge pages (see the module doc). Its length is 0.
pub fn vec_with_huge_pages<T>(n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    advise_huge_pages(&mut v);
    v
}

#[cfg(target_os = "linux")]
fn advise_huge_pages<T>(v: &mut Vec<T>) {
    let bytes = v.capacity() * std::mem::size_of::<T>();
    if bytes < HUGE_ADVICE_BYTES {
        return;
    }
    // The 2 MiB-aligned part of the allocation (madvise needs a page-aligned
    // start; only whole huge pages can be backed by one).
    let start = v.as_mut_ptr() as usize;
    let lo = start.div_ceil(HUGE_PAGE) * HUGE_PAGE;
    let hi = (start + bytes) / HUGE_PAGE * HUGE_PAGE;
    if hi > lo {
        // SAFETY: [lo, hi) lies inside this vector's live allocation; the
        // advice changes how its pages are backed, never their contents. A
        // failure (THP unsupported) leaves the memory as it was: ignored.
        unsafe {
            libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages<T>(_v: &mut Vec<T>) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advised_vectors_are_ordinary_vectors() {
        // Small and large: capacity as asked, empty, usable, freed normally.
        for n in [0usize, 10, 3 << 20] {
            let mut v: Vec<f64> = vec_with_huge_pages(n);
            assert!(v.capacity() >= n);
            assert!(v.is_empty());
            v.extend((0..n).map(|k| k as f64));
            assert_eq!(v.len(), n);
            if n > 0 {
                assert_eq!(v[n - 1], (n - 1) as f64);
            }
        }
    }
}
