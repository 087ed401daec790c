"""The vehicle: parameter files, derailment criteria, the reduced plane models."""
