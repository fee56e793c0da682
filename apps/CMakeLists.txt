# The command line arrives with the run driver.
