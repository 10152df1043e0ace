"""The Buzz virtual machine. Imports nothing heavier than the standard library
(no lark, numpy or pymunk), so precompiled bytecode runs on small robot computers."""
