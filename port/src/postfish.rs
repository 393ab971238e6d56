//! Port of postfish.cpp (E. Bachmann, D. Gay, modified by R. Steven), thesis Appendix C.B:
//! the post-processing main program.

use std::io::Write;

use crate::cpp_runtime::{format_g, Istream};
use crate::postins::Variant;
use crate::postnav::Navigator;
use crate::toetypes::LatLongPosition;

/// The program's files and console: `argv[1]` opened by the caller as `input_file`, the
/// `postScrp` stream (`None`: not written), `cout` and `cerr`.
pub struct Io<'a, 'c> {
    pub input_file: &'a mut dyn Istream,
    pub position_data: Option<&'a mut dyn Write>,
    pub cout: &'c mut dyn Write,
    pub cerr: &'c mut dyn Write,
}

/// What a caller does around the run that the original does not: `configure` sees the
/// navigator just after its construction (where a recompiled toetypes.h would have set other
/// gains), `after_nav_posit` after `initializeNavigator` and after every `navPosit` (the
/// instrumentation the originals' `dump.txt` came from).
pub struct Hooks<'h, 'a> {
    pub configure: &'h mut dyn FnMut(&mut Navigator<'a>),
    pub after_nav_posit: &'h mut dyn FnMut(&Navigator),
}

/// Port of `int main(int argc, char* argv[])`.
///
/// QUIRK(C11): `new char[strlen(argv[1])]` is one byte short for the `strcpy` that follows
/// (a heap overflow by the terminating NUL); the port only keeps the name.
#[allow(
    clippy::write_with_newline,
    reason = "the C++ writes `Initial Position:` with its own newline, as ported"
)]
pub fn main<'a>(argv: &[&str], io: Io<'a, '_>, variant: Variant, hooks: Hooks<'_, 'a>) -> i32 {
    let Io {
        input_file,
        position_data,
        cout,
        cerr,
    } = io;
    let Hooks {
        configure,
        after_nav_posit,
    } = hooks;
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
