from setuptools import find_packages, setup

package_name = 'emobot_common'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    package_data={'emobot_common': ['robot.yaml', 'robot_five_sensor.yaml']},
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description='Shared contract of the EMOBOT graph: names, robot description, QoS and '
                'node helpers.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
