"""Figure functions (matplotlib lives here and above): generic plots and the interactive explorer."""
