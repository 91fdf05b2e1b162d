"""A small grpcurl-like client that works purely through gRPC server reflection (v1alpha).

It lists a server's services and invokes unary or server-streaming methods with a JSON body,
returning the responses as JSON text (camelCase field names, like grpcurl). Nothing generated is
committed: the reflection messages are compiled from Debian's reflection.proto with
grpc_tools.protoc into a temporary directory the first time they are needed (once per process).

Library use:

    with ReflectionClient("127.0.0.1:50051") as client:
        client.list_services()                     # ['grpc.health.v1.Health', ...]
        client.invoke("helm.v1.MissionService/GetMission", '{"mission_id": "m-0001"}')
        # -> ['{\\n  "missionId": "m-0001", ...}']   (one JSON text per response message)

CLI (a subset of grpcurl's syntax):

    /usr/bin/python3 tests/python/reflection_client.py -plaintext localhost:50051 list
    /usr/bin/python3 tests/python/reflection_client.py -plaintext -d '{"mission_id": "m-0001"}' \\
        localhost:50051 helm.v1.MissionService/GetMission

Needs Debian's python3-grpcio, python3-protobuf and python3-grpc-tools (run /usr/bin/python3).
"""

import argparse
import atexit
import importlib.util
import os
import shutil
import sys
import tempfile
import threading

import grpc
from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory

REFLECTION_PROTO = os.environ.get(
    "HELM_REFLECTION_PROTO", "/usr/share/grpc-proto/grpc/reflection/v1alpha/reflection.proto")
REFLECTION_METHOD = "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"
DEFAULT_TIMEOUT_S = 10.0
DEFAULT_STREAM_TIMEOUT_S = 30.0


# -- errors ---------------------------------------------------------------------------------------
class ClientError(Exception):
    """Base class of everything this module raises on purpose."""


class UsageError(ClientError):
    """A malformed method name, an unsupported method kind, a bad command line."""


class BodyParseError(ClientError):
    """The JSON body does not fit the request message (unknown field, wrong type, bad JSON)."""


class ReflectionError(ClientError):
    """The server's reflection service could not resolve what was asked for."""


class RpcError(ClientError):
    """A call ended with a non-OK gRPC status.

    code: grpc.StatusCode; details: the server's message; responses: the JSON texts of the
    messages received before the error (server-streaming calls may deliver some first)."""

    def __init__(self, method, code, details, responses=()):
        self.method = method
        self.code = code
        self.details = details or ""
        self.responses = list(responses)
        super().__init__(f"{method}: {code.name}: {self.details}")


# -- the reflection messages, compiled on first use -----------------------------------------------
_reflection_lock = threading.Lock()
_reflection_pb2 = None


def reflection_pb2():
    """The generated module of reflection.proto (compiled once per process into a temp dir)."""
    global _reflection_pb2
    with _reflection_lock:
        if _reflection_pb2 is not None:
            return _reflection_pb2
        if not os.path.isfile(REFLECTION_PROTO):
            raise ClientError(f"reflection proto not found at {REFLECTION_PROTO} "
                              "(Debian package libgrpc-dev / grpc-proto; or set "
                              "HELM_REFLECTION_PROTO)")
        try:
            from grpc_tools import protoc
        except ImportError as e:
            raise ClientError("grpc_tools is missing (Debian package python3-grpc-tools; run "
                              "/usr/bin/python3)") from e
        # Compile with the proto's canonical name (grpc/reflection/v1alpha/reflection.proto) so
        # that its descriptor matches any other copy registered in this process.
        include_root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
            os.path.abspath(REFLECTION_PROTO)))))
        relative = os.path.relpath(os.path.abspath(REFLECTION_PROTO), include_root)
        out_dir = tempfile.mkdtemp(prefix="helm-reflection-")
        atexit.register(shutil.rmtree, out_dir, True)
        rc = protoc.main(["grpc_tools.protoc", f"-I{include_root}", f"--python_out={out_dir}",
                          relative])
        generated = os.path.join(out_dir, os.path.splitext(relative)[0] + "_pb2.py")
        if rc != 0 or not os.path.isfile(generated):
            raise ClientError(f"grpc_tools.protoc failed (rc {rc}) on {REFLECTION_PROTO}")
        # Loaded under a private name: importing it as grpc.reflection.* would collide with the
        # grpc package itself.
        spec = importlib.util.spec_from_file_location("_helm_reflection_v1alpha_pb2", generated)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        _reflection_pb2 = module
        return module


def _message_class(factory, descriptor):
    get = getattr(message_factory, "GetMessageClass", None)  # protobuf >= 4.22
    if get is not None:
        return get(descriptor)
    return factory.GetPrototype(descriptor)  # protobuf 3.21 / 4.21 API


def _split_method(method):
    """'pkg.Service/Method' (or 'pkg.Service.Method', or with a leading '/') -> (service, name)."""
    name = method.strip().lstrip("/")
    if "/" in name:
        service, _, short = name.rpartition("/")
    else:
        service, _, short = name.rpartition(".")
    if not service or not short or "/" in service:
        raise UsageError(f"method {method!r} is not of the form package.Service/Method")
    return service, short


# -- the client -----------------------------------------------------------------------------------
class ReflectionClient:
    """A channel to one server plus the descriptors learnt from it through reflection."""

    def __init__(self, address, plaintext=True, timeout=DEFAULT_TIMEOUT_S,
                 stream_timeout=DEFAULT_STREAM_TIMEOUT_S):
        self.address = address
        self.timeout = timeout
        self.stream_timeout = stream_timeout
        if plaintext:
            self._channel = grpc.insecure_channel(address)
        else:
            self._channel = grpc.secure_channel(address, grpc.ssl_channel_credentials())
        self._pb2 = reflection_pb2()
        self._reflect = self._channel.stream_stream(
            REFLECTION_METHOD,
            request_serializer=self._pb2.ServerReflectionRequest.SerializeToString,
            response_deserializer=self._pb2.ServerReflectionResponse.FromString)
        self._files = {}  # file name -> FileDescriptorProto, everything fetched so far
        self._pool = None
        self._added = set()  # file names already in self._pool
        self._factory = None

    # context manager / cleanup
    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # reflection
    def _ask(self, timeout=None, **request_fields):
        """One reflection request on its own stream; returns the single response."""
        request = self._pb2.ServerReflectionRequest(host="", **request_fields)
        what = ", ".join(f"{k}={v!r}" for k, v in request_fields.items())
        try:
            for response in self._reflect(iter([request]),
                                          timeout=self.timeout if timeout is None else timeout):
                break
            else:
                raise ReflectionError(f"reflection ({what}): the server sent no response")
        except grpc.RpcError as e:
            raise RpcError("ServerReflectionInfo", e.code(), e.details()) from None
        if response.HasField("error_response"):
            err = response.error_response
            code_name = next((c.name for c in grpc.StatusCode if c.value[0] == err.error_code),
                             str(err.error_code))
            raise ReflectionError(f"reflection ({what}): {code_name}: {err.error_message}")
        return response

    def list_services(self, timeout=None):
        """The fully qualified names of the services the server lists, sorted."""
        response = self._ask(timeout=timeout, list_services="")
        if not response.HasField("list_services_response"):
            raise ReflectionError("reflection (list_services): unexpected response kind")
        return sorted(s.name for s in response.list_services_response.service)

    def _store(self, response, what):
        if not response.HasField("file_descriptor_response"):
            raise ReflectionError(f"reflection ({what}): unexpected response kind")
        names = []
        for raw in response.file_descriptor_response.file_descriptor_proto:
            proto = descriptor_pb2.FileDescriptorProto.FromString(raw)
            self._files.setdefault(proto.name, proto)
            names.append(proto.name)
        return names

    def _fetch_file(self, name):
        """A file's descriptor by name: from the server, else from this process's default pool
        (the well-known types, should a server not serve them)."""
        try:
            self._store(self._ask(file_by_filename=name), f"file_by_filename={name!r}")
        except ReflectionError:
            try:
                found = descriptor_pool.Default().FindFileByName(name)
            except KeyError:
                raise ReflectionError(f"reflection: the server does not know file {name!r} "
                                      "and it is no well-known type") from None
            proto = descriptor_pb2.FileDescriptorProto()
            found.CopyToProto(proto)
            self._files[name] = proto
        if name not in self._files:
            raise ReflectionError(f"reflection: asked for {name!r}, got other files")

    def _load_symbol(self, symbol):
        """Fetches the file defining `symbol` and, recursively, every file it imports."""
        names = self._store(self._ask(file_containing_symbol=symbol),
                            f"file_containing_symbol={symbol!r}")
        if not names:
            raise ReflectionError(f"reflection: no file for symbol {symbol!r}")
        pending = list(names)
        seen = set()
        while pending:
            name = pending.pop()
            if name in seen:
                continue
            seen.add(name)
            if name not in self._files:
                self._fetch_file(name)
            pending.extend(self._files[name].dependency)
        self._add_to_pool(names[0])

    def _add_to_pool(self, root):
        """Adds `root` and its imports to the pool, dependencies first (the C++ pool wants it)."""
        if self._pool is None:
            self._pool = descriptor_pool.DescriptorPool()
            self._factory = message_factory.MessageFactory(self._pool)
        order, visiting = [], set()

        def visit(name):
            if name in self._added or name in order:
                return
            if name in visiting:
                raise ReflectionError(f"reflection: import cycle through {name!r}")
            visiting.add(name)
            for dep in self._files[name].dependency:
                visit(dep)
            visiting.discard(name)
            order.append(name)

        visit(root)
        for name in order:
            self._pool.Add(self._files[name])
            self._added.add(name)

    def method_descriptor(self, method):
        """The MethodDescriptor of 'pkg.Service/Method', resolved through reflection."""
        service_name, short = _split_method(method)
        service = None
        if self._pool is not None:
            try:
                service = self._pool.FindServiceByName(service_name)
            except KeyError:
                service = None
        if service is None:
            self._load_symbol(service_name)
            try:
                service = self._pool.FindServiceByName(service_name)
            except KeyError:
                raise ReflectionError(f"service {service_name!r} is not defined in the file "
                                      "the server returned for it") from None
        found = service.methods_by_name.get(short)
        if found is None:
            known = ", ".join(sorted(service.methods_by_name)) or "none"
            raise ReflectionError(f"service {service_name!r} has no method {short!r} "
                                  f"(it has: {known})")
        return found

    # invocation
    def invoke(self, method, body=None, timeout=None, stream_timeout=None, max_messages=None,
               emit_defaults=False):
        """Calls `method` with the JSON `body` (None or '' -> an empty request).

        Returns a list with the JSON text of every response message (one for a unary method).
        A server-streaming call is read until it ends, until `max_messages` arrived (then it is
        cancelled), or until its deadline (`stream_timeout`, default 30 s), which raises RpcError
        with code DEADLINE_EXCEEDED and the messages received so far in `.responses`."""
        desc = self.method_descriptor(method)
        if desc.client_streaming:
            raise UsageError(f"{desc.full_name} is client-streaming; only unary and "
                             "server-streaming methods are supported")
        request_class = _message_class(self._factory, desc.input_type)
        response_class = _message_class(self._factory, desc.output_type)
        request = request_class()
        text = body if body is not None else ""
        if text.strip():
            try:
                json_format.Parse(text, request, ignore_unknown_fields=False)
            except json_format.ParseError as e:
                raise BodyParseError(f"bad request body for {desc.full_name} "
                                     f"({desc.input_type.full_name}): {e}") from None
        path = f"/{desc.containing_service.full_name}/{desc.name}"
        name = f"{desc.containing_service.full_name}/{desc.name}"

        def to_json(raw):
            message = response_class.FromString(raw)
            return json_format.MessageToJson(message, preserving_proto_field_name=False,
                                             including_default_value_fields=emit_defaults)

        identity = lambda b: b  # noqa: E731  raw bytes in and out
        if not desc.server_streaming:
            call = self._channel.unary_unary(path, request_serializer=identity,
                                             response_deserializer=identity)
            try:
                raw = call(request.SerializeToString(),
                           timeout=self.timeout if timeout is None else timeout)
            except grpc.RpcError as e:
                raise RpcError(name, e.code(), e.details()) from None
            return [to_json(raw)]

        call = self._channel.unary_stream(path, request_serializer=identity,
                                          response_deserializer=identity)
        limit = self.stream_timeout if stream_timeout is None else stream_timeout
        stream = call(request.SerializeToString(), timeout=limit)
        responses = []
        try:
            for raw in stream:
                responses.append(to_json(raw))
                if max_messages is not None and len(responses) >= max_messages:
                    stream.cancel()
                    break
        except grpc.RpcError as e:
            raise RpcError(name, e.code(), e.details(), responses) from None
        return responses


# -- module-level conveniences --------------------------------------------------------------------
def list_services(address, timeout=DEFAULT_TIMEOUT_S, plaintext=True):
    with ReflectionClient(address, plaintext=plaintext, timeout=timeout) as client:
        return client.list_services()


def invoke(address, method, body=None, timeout=DEFAULT_TIMEOUT_S,
           stream_timeout=DEFAULT_STREAM_TIMEOUT_S, max_messages=None, plaintext=True):
    with ReflectionClient(address, plaintext=plaintext, timeout=timeout,
                          stream_timeout=stream_timeout) as client:
        return client.invoke(method, body, max_messages=max_messages)


# -- CLI ------------------------------------------------------------------------------------------
def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="reflection_client.py",
        description="grpcurl-like client through server reflection: "
                    "[-plaintext] [-d BODY] ADDRESS (list | pkg.Service/Method)")
    parser.add_argument("-plaintext", "--plaintext", action="store_true",
                        help="no TLS (the HELM services speak plaintext)")
    parser.add_argument("-d", "--data", metavar="BODY", default=None,
                        help="the request as JSON (default: an empty message)")
    parser.add_argument("-max-time", "--max-time", type=float, default=None, metavar="S",
                        help=f"deadline per call in seconds (default {DEFAULT_TIMEOUT_S:g}; "
                             f"server streams {DEFAULT_STREAM_TIMEOUT_S:g})")
    parser.add_argument("-emit-defaults", "--emit-defaults", action="store_true",
                        help="print fields that hold their default values too")
    parser.add_argument("address", help="host:port")
    parser.add_argument("target", help="'list', or a method: pkg.Service/Method")
    args = parser.parse_args(argv)

    timeout = args.max_time or DEFAULT_TIMEOUT_S
    stream_timeout = args.max_time or DEFAULT_STREAM_TIMEOUT_S
    try:
        with ReflectionClient(args.address, plaintext=args.plaintext, timeout=timeout,
                              stream_timeout=stream_timeout) as client:
            if args.target == "list":
                if args.data is not None:
                    raise UsageError("-d makes no sense with 'list'")
                for name in client.list_services():
                    print(name)
            else:
                try:
                    for text in client.invoke(args.target, args.data,
                                              emit_defaults=args.emit_defaults):
                        print(text, flush=True)
                except RpcError as e:
                    for text in e.responses:
                        print(text)
                    raise
    except RpcError as e:
        print(f"ERROR:\n  Code: {e.code.name}\n  Message: {e.details}", file=sys.stderr)
        return 1
    except ClientError as e:
        print(f"Error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
