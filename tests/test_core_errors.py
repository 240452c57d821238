"""The exceptions of `hydftc.core.errors`: one root, each subclass also its built-in."""

import inspect
import pickle

import pytest

from hydftc.core import errors
from hydftc.core.errors import HydftcError, RegistryError

BUILTINS = {
    "ModelError": ValueError,
    "ConfigError": ValueError,
    "RegistryError": KeyError,
    "SimulationError": RuntimeError,
    "RecordError": ValueError,
    "OutputError": ValueError,
    "CompiledCodeError": TypeError,
}
DEFINED = {name: cls for name, cls in vars(errors).items()
           if inspect.isclass(cls) and issubclass(cls, BaseException)
           and cls.__module__ == errors.__name__}


def test_every_error_is_listed_here():
    assert set(DEFINED) == {"HydftcError", *BUILTINS}


def test_the_root_is_a_plain_exception():
    assert HydftcError.__bases__ == (Exception,)


@pytest.mark.parametrize(("name", "builtin"), sorted(BUILTINS.items()))
def test_every_error_subclasses_the_root_and_its_builtin(name, builtin):
    cls = DEFINED[name]
    assert issubclass(cls, HydftcError) and issubclass(cls, builtin)
    with pytest.raises(builtin, match="^what went wrong$"):
        raise cls("what went wrong")
    with pytest.raises(HydftcError):
        raise cls("what went wrong")


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_errors_survive_pickling_with_their_message(name):
    error = pickle.loads(pickle.dumps(DEFINED[name]("message")))
    assert type(error) is DEFINED[name] and str(error) == "message"


def test_registry_error_message_is_not_quoted_like_a_key_error():
    assert str(KeyError("unknown 'x'")) == "\"unknown 'x'\""
    assert str(RegistryError("unknown 'x'")) == "unknown 'x'"
    assert str(RegistryError()) == ""
