"""The paper's study and the extended study: one user of the product (the product never
imports it); figures and reports built on the library."""

__all__: list = []
