mod exec;
fn main() {}
