//! The binary driven end to end on a code-built head and a short utterance.

mod common;
use common::*;

#[test]
fn smoke() {
    let d = scratch("smoke");
    let pack = sphere_pack(&d);
    let tg = textgrid(&d);
    let o = run(&d, &["trace", pack.to_str().unwrap(), tg.to_str().unwrap()]);
    println!("{}\n{}", stdout(&o), stderr(&o));
    assert!(o.status.success());
}
