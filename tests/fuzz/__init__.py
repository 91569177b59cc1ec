"""The hostile-input harness (issue 11): a table of cases run through the real command line,
and hypothesis-generated inputs run through the functions the command line calls."""
