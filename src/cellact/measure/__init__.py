"""Measured data: time records and frequency responses, read from CSV, TDMS, LVM and UFF."""
