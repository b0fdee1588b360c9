//! Facts the paper states about the Table I cameras.

use eca_core::{CameraSpec, Eca};

#[test]
fn table_i_camera_counts() {
    let focused = Eca::new(&CameraSpec::table_i_focused().validate().unwrap());
    assert_eq!(focused.len(), 273);
    let afocal = Eca::new(&CameraSpec::table_i_afocal().validate().unwrap());
    assert_eq!(afocal.len(), 15);
}
