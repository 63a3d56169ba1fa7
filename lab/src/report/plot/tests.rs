use super::*;

#[test]
fn ticks_are_short() {
    assert_eq!(tick(0.30000000000000004), "0.3");
    assert_eq!(tick(-2.0), "-2");
    assert_eq!(tick(-0.00001), "-1.0e-5");
    assert_eq!(tick(2500000.0), "2.5e6");
    assert_eq!(tick(100000.0), "100000");
    assert_eq!(tick_log10(-3.0), "0.001");
    assert_eq!(tick_log10(1.0), "10");
}

#[test]
fn combining_marks_move_before_their_letter_for_bitmaps_only() {
    assert_eq!(marks_first("x\u{30c}₁ φ\u{302}"), "\u{30c}x₁ \u{302}φ");
    assert_eq!(Txt { bitmap: false }.s("φ\u{302}"), "φ\u{302}");
    assert_eq!(Txt { bitmap: true }.s("φ\u{302}₁"), "\u{302}φ₁");
}
