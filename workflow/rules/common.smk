# Shared helpers for the rules. Values reach jobs through params:, never through globals read
# inside shell commands.


from sheared.provenance import canonical_json


def config_json(section=None):
    """Canonical JSON of the validated config (or one section), for params:."""
    return canonical_json(config if section is None else config[section])


def config_json_of(value):
    """Canonical JSON of any mapping, for params:."""
    return canonical_json(value)


# Conda environment of every rule (used only with --sdm conda).
SHEARED_ENV = "../envs/sheared.yaml"
