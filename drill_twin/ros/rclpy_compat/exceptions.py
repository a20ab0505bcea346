"""rclpy.exceptions subset."""


class ParameterException(Exception):
    def __init__(self, error_msg, parameters=None):
        self.parameters = parameters
        super().__init__(f"{error_msg}: {parameters}" if parameters is not None else error_msg)


class ParameterNotDeclaredException(ParameterException):
    def __init__(self, parameters):
        super().__init__("Invalid access to undeclared parameter(s)", parameters)


class ParameterAlreadyDeclaredException(ParameterException):
    def __init__(self, parameters):
        super().__init__("Parameter(s) already declared", parameters)


class InvalidParameterTypeException(ParameterException):
    def __init__(self, parameter, expected_type):
        self.expected_type = expected_type
        super().__init__(f"Trying to set parameter '{parameter.name}' of type "
                         f"'{getattr(expected_type, 'name', expected_type)}' to a "
                         f"'{parameter.type_.name}' value {parameter.value!r}")


class InvalidParameterValueException(ParameterException):
    def __init__(self, name, value, reason):
        self.reason = reason
        super().__init__(f"Invalid parameter value ({value!r}) for parameter '{name}'. Reason: {reason}")


class ParameterImmutableException(ParameterException):
    def __init__(self, name):
        super().__init__("Attempted to modify read-only parameter", name)


class InvalidHandle(Exception):
    pass


class NotInitializedException(Exception):
    def __init__(self, msg="rclpy.init() has not been called"):
        super().__init__(msg)
