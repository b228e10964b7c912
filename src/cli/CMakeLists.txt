# Command-line front end: flatquad-plan, flatquad-track (see docs/).
