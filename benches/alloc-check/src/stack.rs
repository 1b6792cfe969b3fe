//! Peak stack use of a closure, by stack painting: a fresh thread paints [`SPAN`] bytes
//! below its frame with a pattern, runs the closure, and scans for the deepest byte that no
//! longer holds the pattern. The stack-budget test (`tests/stack_budget.rs`) measures each
//! solver's tick with it.
//!
//! It counts the deepest byte *written*: stack a frame reserves but never writes is not
//! seen (stack probes only OR zero into each page, leaving the paint intact), so a result is
//! a lower bound on the reservation, exact for code that initialises its locals.

use std::hint::black_box;

/// Bytes painted and scanned below the measuring frame; a closure must use less.
pub const SPAN: usize = 512 * 1024;
const PAINT: u8 = 0xA5;
/// Bytes just below the measuring frame that the paint buffer may not reach (the paint
/// function's own frame sits there), skipped by the scan.
const SLACK: usize = 256;

#[inline(never)]
fn paint() {
    let mut buf = [PAINT; SPAN];
    black_box(&mut buf);
}

/// The deepest written byte between `top - SPAN + SLACK` and `top`, as a depth below `top`.
#[inline(never)]
fn deepest(top: usize) -> usize {
    let bottom = top - SPAN + SLACK;
    for addr in bottom..top {
        // SAFETY: [bottom, top) lies inside this thread's stack, which `peak_stack` sized
        // to SPAN plus a margin and `paint` has just written, so every address is mapped and
        // readable; each is read once as a `u8`, for which every bit pattern is valid, and
        // nothing is written. The read is volatile so that it is not assumed to see the
        // dead paint buffer's contents.
        #[allow(unsafe_code)]
        let byte =
            unsafe { core::ptr::read_volatile(core::ptr::with_exposed_provenance::<u8>(addr)) };
        if byte != PAINT {
            return top - addr;
        }
    }
    0
}

/// Runs `f` in a frame of its own, below the measuring frame (inlined, its locals could
/// land above the marker and go unseen).
#[inline(never)]
fn call<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[inline(never)]
fn measure<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let marker = 0u8;
    let top = core::ptr::from_ref(black_box(&marker)).expose_provenance();
    paint();
    let result = black_box(call(f));
    (result, deepest(top))
}

/// Runs `f` on a new thread and returns its result and its peak stack use in bytes
/// (measured from the frame that calls it, so the thread's own start-up is excluded).
/// Panics if `f` used all of [`SPAN`] (the measurement would be a floor, not a peak).
pub fn peak_stack<R: Send>(f: impl FnOnce() -> R + Send) -> (R, usize) {
    let (result, used) = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .stack_size(SPAN + 256 * 1024)
            .spawn_scoped(scope, || measure(f))
            .expect("a measuring thread")
            .join()
            .expect("the measured closure returned")
    });
    assert!(
        used < SPAN - 2 * SLACK,
        "the closure used {used} bytes, all of the {SPAN} painted"
    );
    (result, used)
}
