// The system allocator: with `sans run`'s small recycled blocks mimalloc no longer saves
// anything and its start and exit cost more (docs/performance.md, "Measured facts").
fn main() {
    std::process::exit(sans_oracle::cli::main())
}
