//! Port of postfish.cpp (E. Bachmann, D. Gay, modified by R. Steven), thesis Appendix C.B:
//! the post-processing main program.

use std::io::Write;

use crate::cpp_runtime::{format_g, Istream};
use crate::postins::Variant;
use crate::postnav::Navigator;
use crate::toetypes::LatLongPosition;

/// Port of `int main(int argc, char* argv[])`. `argv[1]` names the data file; the caller
/// opens it as `input_file`. `after_nav_posit` sees the navigator after `initializeNavigator`
/// and after every `navPosit` (the instrumentation the originals' `dump.txt` came from).
///
/// QUIRK(C11): `new char[strlen(argv[1])]` is one byte short for the `strcpy` that follows
/// (a heap overflow by the terminating NUL); the port only keeps the name.
#[allow(clippy::too_many_arguments, reason = "the C++ main's arguments and streams, plus the oracle's two hooks")]
#[allow(clippy::write_with_newline, reason = "the C++ writes `Initial Position:` with its own newline, as ported")]
pub fn main<'a>(
    argv: &[&str],
    input_file: &'a mut dyn Istream,
    position_data: Option<&'a mut dyn Write>,
    variant: Variant,
    configure: &mut dyn FnMut(&mut Navigator<'a>),
    after_nav_posit: &mut dyn FnMut(&Navigator),
    cout: &mut dyn Write,
    cerr: &mut dyn Write,
) -> i32 {
    let mut current_location: LatLongPosition; // Lat/Long of most recent fix
    let mut fix_count = 0;

    if argv.len() == 2 {
        let input_file_name = argv[1]; //explicit script file only

        //Instantiate the navigator
        let mut nav1 = Navigator::new(input_file, position_data, variant);
        configure(&mut nav1);

        let _ = write!(cout, "\nReading data from {input_file_name}");

        //Initialize the navigator
        current_location = nav1.initialize_navigator(cout);
        after_nav_posit(&nav1);

        let _ = write!(cout, "Initial Position:\n");
        //Print the initial position
        print_position(&current_location, cout);

        let mut run_in_complete = nav1.nav_posit(&mut current_location, cerr);
        if run_in_complete {
            after_nav_posit(&nav1);
        }

        while run_in_complete {
            fix_count += 1;

            // Attempt to get a fix from the navigator
            run_in_complete = nav1.nav_posit(&mut current_location, cerr);
            if run_in_complete {
                after_nav_posit(&nav1);
            }
        }
    } else {
        let _ = write!(cout, "\nEnter the data file.\n");
    }

    let _ = writeln!(cout, "\nTotal fixes: {fix_count}");
    0
}

/// Port of `void printPosition(const latLongPosition& posit)`: displays position to the
/// screen.
pub fn print_position(posit: &LatLongPosition, cout: &mut dyn Write) {
    let _ = writeln!(cout, "Latitude: {}", format_g(posit.latitude));
    let _ = writeln!(cout, "Longitude: {}", format_g(posit.longitude));
}
