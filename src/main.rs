fn main() {
    std::process::exit(sans_oracle::cli::main())
}
