"""Certification reports: one folder per problem."""

from certify.report.markdown import write_reports

__all__ = ["write_reports"]
