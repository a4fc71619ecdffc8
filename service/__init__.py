"""Service: request/response types, the pipeline, the Zenoh server and client, the CLI."""
