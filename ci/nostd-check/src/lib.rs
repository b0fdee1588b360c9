//! Proof that eca-core builds and links without `std`.
#![no_std]

extern crate alloc;

use core::alloc::{GlobalAlloc, Layout};

/// An allocator that never allocates: enough to link, and this library is
/// never run.
struct NoAlloc;

// SAFETY-free: returning null is a valid "allocation failed" answer.
unsafe impl GlobalAlloc for NoAlloc {
    unsafe fn alloc(&self, _layout: Layout) -> *mut u8 {
        core::ptr::null_mut()
    }
    unsafe fn dealloc(&self, _ptr: *mut u8, _layout: Layout) {}
}

#[global_allocator]
static ALLOC: NoAlloc = NoAlloc;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Builds the Table I ECA and returns camera 0's view direction in radians.
#[unsafe(no_mangle)]
pub extern "C" fn eca_view_direction_0() -> f64 {
    match eca_core::CameraSpec::table_i_focused().validate() {
        Ok(c) => eca_core::Eca::new(&c)
            .camera(0)
            .map_or(0.0, |cam| cam.view_direction),
        Err(_) => 0.0,
    }
}
