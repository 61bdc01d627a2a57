//! Prints the measured accuracy figures of every (scene, filter, mode) as
//! the markdown table of docs/accuracy.md:
//! `cargo run --release -p fixel-host-tests --bin accuracy`.

fn main() {
    let outcomes = fixel_host_tests::accuracy::run_all();
    print!("{}", fixel_host_tests::accuracy::table(&outcomes));
}
